/* Binding of the Python C API at run time, and the interpreter's start.
 *
 * Three cases, decided once per process and library:
 * - the host is a Python process (fmpy, libcosimpy): Py_IsInitialized is
 *   found in the process and returns true; its interpreter is used as it is;
 * - another FMU's library of this kind already started one in this process:
 *   the same (its libpython was loaded RTLD_GLOBAL, so it is found the same
 *   way), so that all FMUs of a native host share one interpreter;
 * - a native host: the interpreter recorded in resources/uvwaves_python.cfg
 *   at build time (or the one the UVWAVES_PYTHON environment variable names)
 *   is loaded and started, with that interpreter's sys.path.
 * The interpreter is never finalized: a host that owns it finalizes it, and
 * one this library started lives until the process exits (finalizing it
 * under numpy and numba is unsafe, and a later FMU may need it again).
 */
#define _GNU_SOURCE
#include "python_api.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

PythonApi python;

static pthread_mutex_t start_lock = PTHREAD_MUTEX_INITIALIZER;
static int started = 0;

#define CONFIG_FILE "uvwaves_python.cfg"
#define CONFIG_SCRIPT "uvwaves_python.py"
#define MAX_PATHS 64
#define LINE 4096

typedef struct {
    char library[LINE];
    char home[LINE];
    char stdlib[LINE];
    char executable[LINE];
    char paths[MAX_PATHS][LINE];
    int n_paths;
} InterpreterConfig;

static int bind(void *handle, char *error, size_t size)
{
#define BIND(field, symbol)                                                                        \
    do {                                                                                           \
        *(void **)(&python.field) = dlsym(handle, symbol);                                         \
        if (python.field == NULL) {                                                                \
            snprintf(error, size, "the Python library has no function " symbol);                   \
            return -1;                                                                             \
        }                                                                                          \
    } while (0)
    BIND(IsInitialized, "Py_IsInitialized");
    BIND(InitializeEx, "Py_InitializeEx");
    BIND(DecodeLocale, "Py_DecodeLocale");
    BIND(EvalSaveThread, "PyEval_SaveThread");
    BIND(GILStateEnsure, "PyGILState_Ensure");
    BIND(GILStateRelease, "PyGILState_Release");
    BIND(ImportModule, "PyImport_ImportModule");
    BIND(GetAttrString, "PyObject_GetAttrString");
    BIND(CallMethod, "PyObject_CallMethod");
    BIND(CallObject, "PyObject_CallObject");
    BIND(VaBuildValue, "Py_VaBuildValue");
    BIND(FloatAsDouble, "PyFloat_AsDouble");
    BIND(IncRef, "Py_IncRef");
    BIND(DecRef, "Py_DecRef");
    BIND(LongAsLong, "PyLong_AsLong");
    BIND(BytesFromStringAndSize, "PyBytes_FromStringAndSize");
    BIND(BytesAsString, "PyBytes_AsString");
    BIND(BytesSize, "PyBytes_Size");
    BIND(UnicodeFromString, "PyUnicode_FromString");
    BIND(UnicodeAsUTF8String, "PyUnicode_AsUTF8String");
    BIND(ObjectStr, "PyObject_Str");
    BIND(ErrOccurred, "PyErr_Occurred");
    BIND(ErrFetch, "PyErr_Fetch");
    BIND(ErrClear, "PyErr_Clear");
    BIND(SysGetObject, "PySys_GetObject");
    BIND(ListInsert, "PyList_Insert");
    BIND(SequenceContains, "PySequence_Contains");
    BIND(None, "_Py_NoneStruct");
#undef BIND
    /* Needed only to start an interpreter (a later Python may drop them). */
    *(void **)(&python.SetProgramName) = dlsym(handle, "Py_SetProgramName");
    *(void **)(&python.SetPythonHome) = dlsym(handle, "Py_SetPythonHome");
    return 0;
}

static void strip(char *line)
{
    size_t n = strlen(line);
    while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r')) line[--n] = '\0';
}

/* Lines "key=value": library, home, stdlib, executable, path (repeated). */
static void parse_config(FILE *stream, InterpreterConfig *config)
{
    char line[LINE + 16];
    memset(config, 0, sizeof(*config));
    while (fgets(line, sizeof(line), stream) != NULL) {
        strip(line);
        char *value = strchr(line, '=');
        if (value == NULL) continue;
        *value++ = '\0';
        if (strcmp(line, "library") == 0)
            snprintf(config->library, LINE, "%s", value);
        else if (strcmp(line, "home") == 0)
            snprintf(config->home, LINE, "%s", value);
        else if (strcmp(line, "stdlib") == 0)
            snprintf(config->stdlib, LINE, "%s", value);
        else if (strcmp(line, "executable") == 0)
            snprintf(config->executable, LINE, "%s", value);
        else if (strcmp(line, "path") == 0 && config->n_paths < MAX_PATHS)
            snprintf(config->paths[config->n_paths++], LINE, "%s", value);
    }
}

/* A shell word: the text in single quotes, each ' written as '\''. */
static void quote(char *out, size_t size, const char *text)
{
    size_t n = 0;
    if (size < 3) return;
    out[n++] = '\'';
    for (; *text != '\0' && n + 5 < size; ++text) {
        if (*text == '\'') {
            memcpy(out + n, "'\\''", 4);
            n += 4;
        } else
            out[n++] = *text;
    }
    out[n++] = '\'';
    out[n] = '\0';
}

static int read_config(const char *resources, InterpreterConfig *config, char *error, size_t size)
{
    const char *chosen = getenv("UVWAVES_PYTHON");
    char path[LINE];
    if (chosen != NULL && chosen[0] != '\0') {
        /* Ask that interpreter itself, with the script the build used. */
        char command[3 * LINE], executable[LINE], script[LINE];
        if (access(chosen, X_OK) != 0) {
            snprintf(error, size,
                     "UVWAVES_PYTHON='%s' is not an executable file; set it to a "
                     "Python 3 interpreter that has numpy",
                     chosen);
            return -1;
        }
        snprintf(path, sizeof(path), "%s/%s", resources, CONFIG_SCRIPT);
        quote(executable, sizeof(executable), chosen);
        quote(script, sizeof(script), path);
        snprintf(command, sizeof(command), "%s %s 2>/dev/null", executable, script);
        FILE *stream = popen(command, "r");
        if (stream == NULL) {
            snprintf(error, size, "UVWAVES_PYTHON='%s' could not be run", chosen);
            return -1;
        }
        parse_config(stream, config);
        int status = pclose(stream);
        if (status != 0 || config->library[0] == '\0') {
            snprintf(error, size,
                     "UVWAVES_PYTHON='%s' did not describe itself (is it a Python 3 "
                     "interpreter with a shared libpython?)",
                     chosen);
            return -1;
        }
        return 0;
    }
    snprintf(path, sizeof(path), "%s/%s", resources, CONFIG_FILE);
    FILE *stream = fopen(path, "r");
    if (stream == NULL) {
        snprintf(error, size,
                 "no Python interpreter in this process and no %s in the FMU's "
                 "resources; set UVWAVES_PYTHON to a Python 3 interpreter that has numpy",
                 CONFIG_FILE);
        return -1;
    }
    parse_config(stream, config);
    fclose(stream);
    if (config->library[0] == '\0') {
        snprintf(error, size,
                 "the FMU was built with a Python that has no shared libpython; set "
                 "UVWAVES_PYTHON to a Python 3 interpreter with one, that has numpy");
        return -1;
    }
    return 0;
}

static wchar_t *wide(const char *text)
{
    return python.DecodeLocale(text, NULL); /* kept for the process's life */
}

/* sys.path becomes exactly the recorded interpreter's. */
static int set_path(const InterpreterConfig *config, char *error, size_t size)
{
    PyObject *path = python.SysGetObject("path"); /* borrowed */
    if (path == NULL) {
        snprintf(error, size, "the started interpreter has no sys.path");
        return -1;
    }
    PyObject *result = python.CallMethod(path, "clear", NULL);
    if (result == NULL) goto failed;
    python.DecRef(result);
    for (int i = 0; i < config->n_paths; ++i) {
        result = python.CallMethod(path, "append", "s", config->paths[i]);
        if (result == NULL) goto failed;
        python.DecRef(result);
    }
    return 0;
failed:
    python_error_text(error, size);
    return -1;
}

static int start_interpreter(const char *resources, char *error, size_t size)
{
    static InterpreterConfig config; /* large; used once */
    char reason[LINE];
    if (read_config(resources, &config, error, size) != 0) return -1;
    const char *fix = "set UVWAVES_PYTHON to a Python 3 interpreter that has numpy";
    if (access(config.library, R_OK) != 0) {
        snprintf(error, size,
                 "the Python library '%s' of the interpreter '%s' recorded for this "
                 "FMU does not exist; %s",
                 config.library, config.executable, fix);
        return -1;
    }
    char landmark[LINE + 8];
    snprintf(landmark, sizeof(landmark), "%s/os.py", config.stdlib);
    if (access(landmark, R_OK) != 0) {
        snprintf(error, size,
                 "the Python standard library '%s' of the interpreter '%s' recorded "
                 "for this FMU does not exist; %s",
                 config.stdlib, config.executable, fix);
        return -1;
    }
    void *handle = dlopen(config.library, RTLD_NOW | RTLD_GLOBAL);
    if (handle == NULL) {
        snprintf(error, size, "cannot load the Python library '%s' (%s); %s", config.library,
                 dlerror(), fix);
        return -1;
    }
    if (bind(handle, reason, sizeof(reason)) != 0) {
        snprintf(error, size, "%s ('%s'); %s", reason, config.library, fix);
        return -1;
    }
    if (!python.IsInitialized()) {
        if (python.SetProgramName == NULL || python.SetPythonHome == NULL) {
            snprintf(error, size,
                     "the Python library '%s' cannot be configured by this FMU "
                     "(no Py_SetPythonHome); %s",
                     config.library, fix);
            return -1;
        }
        python.SetPythonHome(wide(config.home));
        python.SetProgramName(wide(config.executable));
        python.InitializeEx(0); /* 0: the host keeps its signal handlers */
        if (set_path(&config, error, size) != 0) return -1;
        python.EvalSaveThread(); /* the GIL is taken per call, from any thread */
    }
    return 0;
}

int python_start(const char *resources, char *error, size_t size)
{
    int result = 0;
    pthread_mutex_lock(&start_lock);
    if (!started) {
        int (*initialized)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
        if (initialized != NULL && initialized()) {
            result = bind(RTLD_DEFAULT, error, size);
        } else {
            result = start_interpreter(resources, error, size);
        }
        started = result == 0;
    }
    pthread_mutex_unlock(&start_lock);
    return result;
}

void python_error_text(char *text, size_t size)
{
    PyObject *type = NULL, *value = NULL, *traceback = NULL;
    snprintf(text, size, "unknown Python error");
    if (python.ErrOccurred == NULL || python.ErrOccurred() == NULL) return;
    python.ErrFetch(&type, &value, &traceback);
    PyObject *object = value != NULL ? value : type;
    PyObject *name = type != NULL ? python.GetAttrString(type, "__name__") : NULL;
    PyObject *string = object != NULL ? python.ObjectStr(object) : NULL;
    PyObject *name_bytes = name != NULL ? python.UnicodeAsUTF8String(name) : NULL;
    PyObject *bytes = string != NULL ? python.UnicodeAsUTF8String(string) : NULL;
    if (bytes != NULL) {
        snprintf(text, size, "%s: %s",
                 name_bytes != NULL ? python.BytesAsString(name_bytes) : "error",
                 python.BytesAsString(bytes));
    }
    PyObject *objects[] = {bytes, name_bytes, string, name, type, value, traceback};
    for (size_t i = 0; i < sizeof(objects) / sizeof(objects[0]); ++i) {
        if (objects[i] != NULL) python.DecRef(objects[i]);
    }
    python.ErrClear();
}
