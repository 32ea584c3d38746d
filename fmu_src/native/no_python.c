/* The Python backend of a build without Python (Windows): the FMU runs on
 * its compiled backend alone, and says so where that cannot be. */
#include "slave.h"

int python_open(Slave *slave, const char *token, int visible, const char *why_not_compiled)
{
    (void)token, (void)visible;
    slave_log(slave, STATUS_ERROR,
              "uvwaves: this FMU's native library for this platform runs the compiled model "
              "only, and it cannot run here: %s",
              why_not_compiled);
    return -1;
}
