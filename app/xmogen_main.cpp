#include "app/cli/cli.h"

int main(int argc, char** argv) { return xmogen::cli::run(argc, argv); }
