// chaostrack predictors: the predictor types and their declared parameters.
#include "cli_common.hpp"

#include "chaostrack/predictor/factory.hpp"

#include <fmt/format.h>

#include <iostream>

namespace chaostrack::cli {

int predictors_command(const std::vector<std::string> &given) {
  return report_errors("predictors", [&] {
    std::vector<std::string> args, plugins, python_files;
    for (std::size_t i = 0; i < given.size(); ++i)
      if (given[i] == "--plugin" || given[i] == "--python") {
        if (i + 1 == given.size())
          throw std::invalid_argument(given[i] + " needs a PATH");
        auto &paths = given[i] == "--plugin" ? plugins : python_files;
        paths.push_back(given[++i]);
      } else {
        args.push_back(given[i]);
      }
    load_plugins(plugins);
    const auto python = load_python_files(python_files);
    const auto &registry = predictor::predictor_registry();
    if (args.size() == 1 && (args[0] == "--help" || args[0] == "-h")) {
      std::cout << "usage: chaostrack predictors            every type, one line each\n"
                   "       chaostrack predictors TYPE       its parameters (Markdown table)\n"
                   "       chaostrack predictors --markdown every type's table, as in "
                   "predictor/README.md\n"
                   "       --plugin PATH (repeatable)       with a plugin's types too\n"
                   "       --python FILE.py (repeatable)    with the types it registers too\n";
      return kExitOk;
    }
    if (args.empty()) {
      for (const auto &name : registry.names())
        std::cout << fmt::format("{:<14} {}\n", name, registry.at(name).summary);
      return kExitOk;
    }
    if (args.size() != 1)
      throw std::invalid_argument("expected at most one argument: a type or --markdown");
    std::cout << (args[0] == "--markdown" ? predictor::parameter_docs(registry)
                                          : predictor::parameter_docs(registry.at(args[0])));
    return kExitOk;
  });
}

} // namespace chaostrack::cli
