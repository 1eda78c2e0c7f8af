// A plugin that needs a function the loading program does not have (as one
// built against another chaostrack would): dlopen fails and names it.
#include <chaostrack/predictor/plugin.hpp>

namespace chaostrack::predictor {
void a_function_no_chaostrack_has(int); // declared, defined nowhere
}

namespace {
void register_nothing() { chaostrack::predictor::a_function_no_chaostrack_has(1); }
} // namespace

CHAOSTRACK_PLUGIN(register_nothing)
