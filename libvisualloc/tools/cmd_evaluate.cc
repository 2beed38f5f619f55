// visualloc evaluate: placeholder until its issue lands (prints an error, exits 2).
#include "cli_args.h"
#include "commands.h"

namespace visualloc::cli {

int runEvaluate(int, char**) { throw CliError("'evaluate' is not built yet"); }

}  // namespace visualloc::cli
