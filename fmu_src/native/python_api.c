/* Binding of the Python C API at run time, and the interpreter's start.
 *
 * Three cases, decided once per process and library:
 * - the host is a Python process (fmpy, libcosimpy): Py_IsInitialized is
 *   found in the process and returns true; its interpreter is used as it is;
 * - another FMU's library of this kind already started one in this process:
 *   the same (its libpython was loaded RTLD_GLOBAL, so it is found the same
 *   way), so that all FMUs of a native host share one interpreter;
 * - a native host: the first usable one of the interpreter the
 *   UVWAVES_PYTHON environment variable names, the one recorded in
 *   resources/uvwaves_python.cfg at build time, and python3 on PATH (usable:
 *   its shared libpython, standard library and numpy are there) is loaded
 *   and started, with that interpreter's sys.path; when none is, the one-line
 *   failure says what was tried and why each was not taken.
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
    char numpy[LINE]; /* numpy's __init__.py ("" without numpy) */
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
        else if (strcmp(line, "numpy") == 0)
            snprintf(config->numpy, LINE, "%s", value);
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

/* The description of the interpreter ``executable`` by itself (the script the
 * build used, from the FMU's resources); 0 when it gave one. */
static int describe(const char *executable, const char *resources, InterpreterConfig *config)
{
    char command[3 * LINE], quoted[LINE], script[LINE], path[LINE];
    snprintf(path, sizeof(path), "%s/%s", resources, CONFIG_SCRIPT);
    quote(quoted, sizeof(quoted), executable);
    quote(script, sizeof(script), path);
    snprintf(command, sizeof(command), "%s %s 2>/dev/null", quoted, script);
    FILE *stream = popen(command, "r");
    if (stream == NULL) return -1;
    parse_config(stream, config);
    return pclose(stream) == 0 && config->library[0] != '\0' ? 0 : -1;
}

/* NULL when the described interpreter can be started here with numpy; else why not. */
static const char *unusable(const InterpreterConfig *config)
{
    char landmark[LINE + 8];
    snprintf(landmark, sizeof(landmark), "%s/os.py", config->stdlib);
    if (config->library[0] == '\0') return "no shared libpython";
    if (access(config->library, R_OK) != 0) return "its libpython is gone";
    if (access(landmark, R_OK) != 0) return "its standard library is gone";
    if (config->numpy[0] == '\0' || access(config->numpy, R_OK) != 0) return "no numpy";
    return NULL;
}

/* python3 on PATH into ``found``; 0 when there is one. */
static int on_path(char *found, size_t size)
{
    const char *path = getenv("PATH");
    char folders[LINE];
    snprintf(folders, sizeof(folders), "%s", path != NULL ? path : "");
    char *rest = NULL;
    for (char *folder = strtok_r(folders, ":", &rest); folder != NULL;
         folder = strtok_r(NULL, ":", &rest)) {
        snprintf(found, size, "%s/python3", folder);
        if (access(found, X_OK) == 0) return 0;
    }
    return -1;
}

/* Appends "; what: why" (or "what: why" first) to the list of tries. */
static void tried(char *list, size_t size, const char *what, const char *why)
{
    size_t n = strlen(list);
    snprintf(list + n, size - n, "%s%s: %s", n > 0 ? "; " : "", what, why);
}

/* The first usable interpreter of UVWAVES_PYTHON, the recorded one and python3 on
 * PATH into ``config``: 0, or 1 with ``note`` saying which earlier ones were
 * passed over; -1 with ``error`` listing every try. */
static int find_interpreter(const char *resources, InterpreterConfig *config, char *note,
                            char *error, size_t size)
{
    char list[3 * LINE] = "", what[LINE + 64], path[LINE];
    const char *why;
    const char *chosen = getenv("UVWAVES_PYTHON");
    if (chosen != NULL && chosen[0] != '\0') {
        snprintf(what, sizeof(what), "UVWAVES_PYTHON='%s'", chosen);
        if (access(chosen, X_OK) != 0)
            tried(list, sizeof(list), what, "not an executable file");
        else if (describe(chosen, resources, config) != 0)
            tried(list, sizeof(list), what, "did not describe itself (a Python 3?)");
        else if ((why = unusable(config)) != NULL)
            tried(list, sizeof(list), what, why);
        else
            return 0;
    }
    snprintf(path, sizeof(path), "%s/%s", resources, CONFIG_FILE);
    FILE *stream = fopen(path, "r");
    if (stream == NULL) {
        tried(list, sizeof(list), "the recorded interpreter", "no " CONFIG_FILE);
    } else {
        parse_config(stream, config);
        fclose(stream);
        snprintf(what, sizeof(what), "the recorded interpreter '%s'", config->executable);
        if ((why = unusable(config)) == NULL) goto found;
        tried(list, sizeof(list), what, why);
    }
    if (on_path(path, sizeof(path)) != 0) {
        tried(list, sizeof(list), "python3 on PATH", "none");
    } else {
        snprintf(what, sizeof(what), "python3 on PATH ('%s')", path);
        if (describe(path, resources, config) != 0)
            tried(list, sizeof(list), what, "did not describe itself");
        else if ((why = unusable(config)) != NULL)
            tried(list, sizeof(list), what, why);
        else
            goto found;
    }
    snprintf(error, size,
             "no usable Python interpreter (tried %s); install numpy in one, or set "
             "UVWAVES_PYTHON to a Python 3 interpreter that has it",
             list);
    return -1;
found:
    if (list[0] == '\0') return 0;
    snprintf(note, size, "using %s (passed over %s)", what, list);
    return 1;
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

/* 0 (or 1 with a note in ``error``: see find_interpreter) once started; -1. */
static int start_interpreter(const char *resources, char *error, size_t size)
{
    static InterpreterConfig config; /* large; used once */
    char reason[LINE];
    int found = find_interpreter(resources, &config, error, error, size);
    if (found < 0) return -1;
    const char *fix = "set UVWAVES_PYTHON to a Python 3 interpreter that has numpy";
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
    return found;
}

int python_start(const char *resources, char *error, size_t size)
{
    int result = 0; /* start_interpreter's: 0, 1 with a note, -1 */
    pthread_mutex_lock(&start_lock);
    if (!started) {
        int (*initialized)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
        if (initialized != NULL && initialized()) {
            result = bind(RTLD_DEFAULT, error, size);
        } else {
            result = start_interpreter(resources, error, size);
        }
        started = result >= 0;
    }
    pthread_mutex_unlock(&start_lock);
    return result < 0 ? STATUS_ERROR : result > 0 ? STATUS_WARNING : STATUS_OK;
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
