/* The Python backend of a build without Python (Windows, aarch64): the FMU
 * runs on its compiled backend alone, and says so where that cannot be. */
#include <stdio.h>

#include "backends.h"

int python_open(Slave *slave, const OpenRequest *request, char *why, size_t size)
{
    (void)slave;
    snprintf(why, size,
             "this FMU's native library for this platform runs the compiled model only, and it "
             "cannot run here: %s",
             request->why_not_before);
    return STATUS_DISCARD;
}
