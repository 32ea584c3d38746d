/* The backends, as slave_new tries them (backends.c's table). */
#ifndef UVWAVES_BACKENDS_H
#define UVWAVES_BACKENDS_H

#include "slave.h"

/* What slave_new asks of a backend: the GUID or instantiation token the host
 * read, whether the host shows a window, and why the backends before this
 * one could not run the slave ("" for the first). */
typedef struct {
    const char *token;
    int visible;
    const char *why_not_before;
} OpenRequest;

/* A backend's constructor: STATUS_OK when it runs the slave (slave->backend
 * and the value buffers set), STATUS_DISCARD when it cannot here (``why``:
 * one line, for the next), STATUS_ERROR when the instance must not be made
 * (logged). */
typedef int (*BackendOpener)(Slave *slave, const OpenRequest *request, char *why, size_t size);

extern const BackendOpener SLAVE_BACKENDS[];
extern const size_t N_SLAVE_BACKENDS;

int compiled_open(Slave *slave, const OpenRequest *request, char *why, size_t size);
int python_open(Slave *slave, const OpenRequest *request, char *why, size_t size);

#endif
