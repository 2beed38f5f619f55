// visualloc bench: placeholder until its issue lands (prints an error, exits 2).
#include "cli_args.h"
#include "commands.h"

namespace visualloc::cli {

int runBench(int, char**) { throw CliError("'bench' is not built yet"); }

}  // namespace visualloc::cli
