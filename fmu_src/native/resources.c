/* See resources.h. */
#include "resources.h"

#include <stdio.h>
#include <string.h>

static int hex(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

int resource_path(const char *location, char *path, size_t size)
{
    if (location == NULL || size == 0) return STATUS_ERROR;
    const char *source = location;
    int uri = strncmp(location, "file:", 5) == 0;
    if (uri) {
        source = location + 5;
        if (strncmp(source, "///", 3) == 0)
            source += 2;
        else if (strncmp(source, "//localhost/", 12) == 0)
            source += 11;
        else if (strncmp(source, "//", 2) == 0)
            return STATUS_ERROR; /* another host */
    } else if (strstr(location, "://") != NULL) {
        return STATUS_ERROR;
    }
#ifdef _WIN32
    /* file:///C:/dir: the drive letter starts the path */
    if (uri && source[0] == '/' && source[1] != '\0' && source[2] == ':') ++source;
#endif
    size_t n = 0;
    for (; *source != '\0'; ++source) {
        char c = *source;
        if (uri && c == '%' && hex(source[1]) >= 0 && hex(source[2]) >= 0) {
            c = (char)(hex(source[1]) * 16 + hex(source[2]));
            source += 2;
        }
        if (n + 1 >= size) return STATUS_ERROR;
        path[n++] = c;
    }
    while (n > 1 && path[n - 1] == '/') --n;
    path[n] = '\0';
    return n > 0 ? STATUS_OK : STATUS_ERROR;
}
