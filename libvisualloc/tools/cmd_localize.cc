// visualloc localize: placeholder until its issue lands (prints an error, exits 2).
#include "cli_args.h"
#include "commands.h"

namespace visualloc::cli {

int runLocalize(int, char**) { throw CliError("'localize' is not built yet"); }

}  // namespace visualloc::cli
