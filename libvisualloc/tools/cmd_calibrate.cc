// visualloc calibrate: placeholder until its issue lands (prints an error, exits 2).
#include "cli_args.h"
#include "commands.h"

namespace visualloc::cli {

int runCalibrate(int, char**) { throw CliError("'calibrate' is not built yet"); }

}  // namespace visualloc::cli
