/* The registry of live handles; see fmu_registry.h. A plain array searched
 * from the end: importers hold a few instances and states, and the newest
 * are the ones in use. */
#include "fmu_registry.h"

#include <stdlib.h>

#ifdef _WIN32
#include <windows.h>
static SRWLOCK lock = SRWLOCK_INIT;
#define LOCK() AcquireSRWLockExclusive(&lock)
#define UNLOCK() ReleaseSRWLockExclusive(&lock)
#else
#include <pthread.h>
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
#define LOCK() pthread_mutex_lock(&lock)
#define UNLOCK() pthread_mutex_unlock(&lock)
#endif

typedef struct {
    const void *handle;
    int kind;
} Entry;

/* Process-wide by necessity (a freed handle has no instance to look in);
 * allocated with malloc, not the importer's allocator, and released when
 * the last handle goes so that nothing is left at exit. */
static Entry *entries;
static size_t count, capacity;

static size_t find(const void *handle, int kind)
{
    for (size_t i = count; i-- > 0;)
        if (entries[i].handle == handle && entries[i].kind == kind) return i;
    return (size_t)-1;
}

int registry_add(const void *handle, int kind)
{
    int failed = 0;
    LOCK();
    if (count == capacity) {
        const size_t grown = capacity ? 2 * capacity : 16;
        Entry *bigger = (Entry *)realloc(entries, grown * sizeof *entries);
        if (bigger) {
            entries = bigger;
            capacity = grown;
        } else {
            failed = 1;
        }
    }
    if (!failed) {
        entries[count].handle = handle;
        entries[count].kind = kind;
        count++;
    }
    UNLOCK();
    return failed;
}

int registry_remove(const void *handle, int kind)
{
    LOCK();
    const size_t i = handle ? find(handle, kind) : (size_t)-1;
    const int found = i != (size_t)-1;
    if (found) {
        entries[i] = entries[--count];
        if (count == 0) {
            free(entries);
            entries = NULL;
            capacity = 0;
        }
    }
    UNLOCK();
    return found;
}

int registry_has(const void *handle, int kind)
{
    if (!handle) return 0;
    LOCK();
    const int found = find(handle, kind) != (size_t)-1;
    UNLOCK();
    return found;
}
