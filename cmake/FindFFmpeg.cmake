# FFmpeg's libraries (Debian libavcodec-dev, libavformat-dev, libavutil-dev)
# ship pkg-config files, no CMake package: provide the imported target
# FFmpeg::FFmpeg over libavcodec, libavformat and libavutil.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(FFmpeg QUIET IMPORTED_TARGET libavcodec>=59 libavformat>=59 libavutil>=57)
endif()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(FFmpeg REQUIRED_VARS FFmpeg_LINK_LIBRARIES
                                  VERSION_VAR FFmpeg_libavcodec_VERSION)
if(FFmpeg_FOUND AND NOT TARGET FFmpeg::FFmpeg)
  add_library(FFmpeg::FFmpeg INTERFACE IMPORTED)
  target_link_libraries(FFmpeg::FFmpeg INTERFACE PkgConfig::FFmpeg)
endif()
