// visualloc simulate: placeholder until its issue lands (prints an error, exits 2).
#include "cli_args.h"
#include "commands.h"

namespace visualloc::cli {

int runSimulate(int, char**) { throw CliError("'simulate' is not built yet"); }

}  // namespace visualloc::cli
