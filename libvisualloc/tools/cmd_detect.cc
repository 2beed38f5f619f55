// visualloc detect: placeholder until its issue lands (prints an error, exits 2).
#include "cli_args.h"
#include "commands.h"

namespace visualloc::cli {

int runDetect(int, char**) { throw CliError("'detect' is not built yet"); }

}  // namespace visualloc::cli
