# How the project builds fast; each piece is kept because it measured faster
# (tests/README.md, "The time budget").
#
# A compiler cache: ccache, when installed, compiles each source once per
# machine, whichever checkout asks. Its base directory is this checkout, so
# paths inside it enter the hash as relative ones and a clone at another path
# hits what this one compiled; -ffile-prefix-map (chaostrack_configure_target)
# makes the objects themselves path-free (file names in messages and debug
# information relative to the checkout).
option(CHAOSTRACK_CCACHE "Compile through ccache when it is installed" ON)
if(CHAOSTRACK_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(CHAOSTRACK_CCACHE_PROGRAM ccache)
  find_program(CHAOSTRACK_ENV_PROGRAM env)
  if(CHAOSTRACK_CCACHE_PROGRAM AND CHAOSTRACK_ENV_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${CHAOSTRACK_ENV_PROGRAM} CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}
                                    ${CHAOSTRACK_CCACHE_PROGRAM})
    message(STATUS "Compiling through ${CHAOSTRACK_CCACHE_PROGRAM}")
  else()
    message(STATUS "ccache not found: compiling without a cache")
  endif()
endif()

# A faster linker: mold, when installed and the compiler takes -fuse-ld=mold.
option(CHAOSTRACK_MOLD "Link with mold when it is installed" ON)
if(CHAOSTRACK_MOLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX -fuse-ld=mold CHAOSTRACK_HAVE_MOLD)
  if(CHAOSTRACK_HAVE_MOLD)
    add_link_options(-fuse-ld=mold)
  endif()
endif()
