/* The FMU's resources folder from what the host passes at instantiation. */
#ifndef UVWAVES_RESOURCES_H
#define UVWAVES_RESOURCES_H

#include <stddef.h>

#include "states.h"

#define RESOURCE_PATH 4096

/* ``location`` is a file URI (FMI 2.0: file:///dir/resources/, file:/dir,
 * file://localhost/dir, percent-encoded) or a plain path (FMI 3.0); the folder
 * goes to ``path`` without a trailing slash: STATUS_OK; STATUS_ERROR for anything else. */
int resource_path(const char *location, char *path, size_t size);

#endif
