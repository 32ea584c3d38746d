/* The backends slave_new tries, in order: the compiled one where it can run
 * the slave, else the Python one (no_python.c's where the library has none). */
#include "backends.h"

const BackendOpener SLAVE_BACKENDS[] = {compiled_open, python_open};
const size_t N_SLAVE_BACKENDS = sizeof(SLAVE_BACKENDS) / sizeof(*SLAVE_BACKENDS);
