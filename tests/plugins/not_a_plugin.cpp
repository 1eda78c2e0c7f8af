// A shared library that is not a chaostrack plugin: it exports neither entry point.
extern "C" __attribute__((visibility("default"))) int some_other_library_function() { return 7; }
