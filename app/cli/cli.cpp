#include "app/cli/cli.h"

#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "app/cli/args.h"
#include "app/cli/commands.h"

namespace xmogen::cli {

namespace {

// Every verb, in the order `xmogen --help` lists them.
const std::vector<const Command*> kCommands = {
    &kDataSynthCommand,
    &kDataStatsCommand,
    &kDataImportCommand,
    &kDataMergeCommand,
    &kBenchSynthCommand,
    &kSpeciesBuildCommand,
    &kSpeciesConditionCommand,
    &kExportCommand,
    &kConvertCommand,
    &kRenderCommand,
    &kTposeCommand,
    &kTrainCommand,
    &kGenerateCommand,
    &kEditCommand,
    &kTransitionCommand,
    &kEvalCommand,
    &kBenchTrainCommand,
    &kBenchGenerateCommand,
};

void printOverview(std::ostream& os) {
  os << "usage: xmogen VERB [SUBVERB] [options]   (xmogen VERB SUBVERB --help for details)\n\n";
  for (const Command* c : kCommands) {
    std::string name = std::string(c->verb) + (*c->subverb ? std::string(" ") + c->subverb : "");
    os << "  " << name << std::string(name.size() < 22 ? 22 - name.size() : 1, ' ') << c->summary
       << "\n";
  }
  os << "\nExit codes: 0 success, 1 runtime error, 2 usage error.\n";
}

}  // namespace

int run(int argc, char** argv) {
  std::vector<std::string> a(argv + 1, argv + argc);
  if (a.empty() || a[0] == "--help" || a[0] == "-h" || a[0] == "help") {
    printOverview(a.empty() ? std::cerr : std::cout);
    return a.empty() ? 2 : 0;
  }
  const Command* found = nullptr;
  bool verb_known = false;
  for (const Command* c : kCommands) {
    if (a[0] != c->verb) continue;
    verb_known = true;
    if (*c->subverb == '\0' || (a.size() > 1 && a[1] == c->subverb)) {
      found = c;
      break;
    }
  }
  if (!found) {
    if (verb_known && (a.size() == 1 || a[1] == "--help" || a[1] == "-h")) {
      std::ostream& os = a.size() == 1 ? std::cerr : std::cout;
      os << "xmogen " << a[0] << ": choose one of:\n";
      for (const Command* c : kCommands)
        if (a[0] == c->verb)
          os << "  xmogen " << c->verb << " " << c->subverb << "  " << c->summary << "\n";
      return a.size() == 1 ? 2 : 0;
    }
    std::cerr << "xmogen: unknown command '" << a[0]
              << (a.size() > 1 && verb_known ? " " + a[1] : "") << "' (try xmogen --help)\n";
    return 2;
  }
  const size_t skip = *found->subverb ? 2 : 1;
  std::vector<std::string> rest(a.begin() + skip, a.end());
  const std::string name = std::string("xmogen ") + found->verb +
                           (*found->subverb ? std::string(" ") + found->subverb : "");
  for (const std::string& r : rest) {
    if (r == "--help" || r == "-h") {
      std::cout << found->usage;
      return 0;
    }
  }
  try {
    return found->run(rest);
  } catch (const UsageError& e) {
    std::cerr << name << ": " << e.what() << "\n\n" << found->usage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace xmogen::cli
