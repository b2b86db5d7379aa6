// xmogen-studio: the authoring app. Thin main (DESIGN: app/ has thin mains): options, then
// app/studio/studio_app.h; usage errors exit 2, run-time and script errors 1, never an abort.
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "app/studio/studio_app.h"
#include "app/studio/studio_options.h"
#include "app/studio/studio_script.h"

int main(int argc, char** argv) {
  using namespace xmogen::studio;
  StudioOptions options;
  try {
    options = parseStudioOptions(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const UsageError& e) {
    std::cerr << "xmogen-studio: " << e.what() << " (xmogen-studio --help lists the options)\n";
    return 2;
  }
  if (options.help) {
    std::cout << studioUsage();
    return 0;
  }
  try {
    return runStudio(options);
  } catch (const ScriptError& e) {
    std::cerr << "xmogen-studio: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "xmogen-studio: error: " << e.what() << "\n";
  }
  return 1;
}
