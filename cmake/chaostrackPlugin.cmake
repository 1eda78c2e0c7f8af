# chaostrack_add_plugin(<name> <source>...): a run-time predictor plugin,
# <name>.so, for chaostrack run|sweep|experiment --plugin. It compiles against
# chaostrack's headers and links none of its libraries: the program loading it
# has them (and exports them), so the plugin registers in that program's registry.
function(chaostrack_add_plugin name)
  add_library(${name} MODULE ${ARGN})
  target_link_libraries(${name} PRIVATE chaostrack::plugin)
  set_target_properties(${name} PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
                                           VISIBILITY_INLINES_HIDDEN ON)
endfunction()
