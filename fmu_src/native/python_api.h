/* The Python C API, bound at run time.
 *
 * The FMU's library never links libpython: in a Python host it uses the
 * host's interpreter (whatever its minor version: only functions of the
 * stable ABI are used), in a native host it loads the interpreter recorded
 * when the FMU was built, or the one UVWAVES_PYTHON names. Every function is
 * looked up with dlsym, so the library loads with RTLD_NOW anywhere and has
 * no undefined Python symbols.
 */
#ifndef UVWAVES_PYTHON_API_H
#define UVWAVES_PYTHON_API_H

#include <stdarg.h>
#include <stddef.h>
#include <sys/types.h>
#include <wchar.h>

#include "states.h"

typedef struct _object PyObject;
typedef ssize_t Py_ssize_t;
typedef int PyGILState_STATE;

typedef struct {
    int (*IsInitialized)(void);
    void (*InitializeEx)(int);
    void (*SetProgramName)(const wchar_t *);
    void (*SetPythonHome)(const wchar_t *);
    wchar_t *(*DecodeLocale)(const char *, size_t *);
    void *(*EvalSaveThread)(void);
    PyGILState_STATE (*GILStateEnsure)(void);
    void (*GILStateRelease)(PyGILState_STATE);
    PyObject *(*ImportModule)(const char *);
    PyObject *(*GetAttrString)(PyObject *, const char *);
    PyObject *(*CallMethod)(PyObject *, const char *, const char *, ...);
    PyObject *(*CallObject)(PyObject *, PyObject *);
    PyObject *(*VaBuildValue)(const char *, va_list);
    double (*FloatAsDouble)(PyObject *);
    void (*IncRef)(PyObject *);
    void (*DecRef)(PyObject *);
    long (*LongAsLong)(PyObject *);
    PyObject *(*BytesFromStringAndSize)(const char *, Py_ssize_t);
    char *(*BytesAsString)(PyObject *);
    Py_ssize_t (*BytesSize)(PyObject *);
    PyObject *(*UnicodeFromString)(const char *);
    PyObject *(*UnicodeAsUTF8String)(PyObject *);
    PyObject *(*ObjectStr)(PyObject *);
    PyObject *(*ErrOccurred)(void);
    void (*ErrFetch)(PyObject **, PyObject **, PyObject **);
    void (*ErrClear)(void);
    PyObject *(*SysGetObject)(const char *);
    int (*ListInsert)(PyObject *, Py_ssize_t, PyObject *);
    int (*SequenceContains)(PyObject *, PyObject *);
    PyObject *None;
} PythonApi;

extern PythonApi python;

/* Bind the API and make sure an interpreter runs, once per process and
 * library; ``resources`` is the FMU's resources folder (it holds the
 * interpreter recorded at build time). Returns STATUS_OK, or STATUS_WARNING
 * when it started an interpreter after passing over others (a one-line note
 * in ``error``); on failure STATUS_ERROR with a one-line reason in
 * ``error``, listing what was tried.
 * Safe to call from several threads. */
int python_start(const char *resources, char *error, size_t size);

/* The current Python exception as text (cleared), into ``text``. */
void python_error_text(char *text, size_t size);

#endif
