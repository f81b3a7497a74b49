/* The FMU's one global: a mutex-guarded set of the live instance and FMU
 * state pointers, so that a check of a handle the importer passes (freed,
 * foreign or never ours) never reads memory through it. It holds no model
 * data. */
#ifndef SEAT_FMU_REGISTRY_H
#define SEAT_FMU_REGISTRY_H

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

enum { HANDLE_INSTANCE = 1, HANDLE_STATE = 2 };

/* 0 on success, nonzero if out of memory. */
int registry_add(const void *handle, int kind);
/* Removes handle if it is live and of that kind; returns whether it was. */
int registry_remove(const void *handle, int kind);
/* Whether handle is live and of that kind (compares pointers only). */
int registry_has(const void *handle, int kind);

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif

#endif
