/*
 * The fuzz targets' property check: a violated property prints what failed and aborts, so
 * libFuzzer records the input as a crash.
 */
#ifndef CRANE_FUZZ_CHECK_H
#define CRANE_FUZZ_CHECK_H

#include <stdio.h>
#include <stdlib.h>

#define CHECK(cond, ...)                                                                         \
    do {                                                                                         \
        if (!(cond)) {                                                                           \
            (void)fprintf(stderr, "PROPERTY VIOLATED: %s\n  ", #cond);                           \
            (void)fprintf(stderr, __VA_ARGS__);                                                  \
            (void)fprintf(stderr, "\n");                                                         \
            abort();                                                                             \
        }                                                                                        \
    } while (0)

#endif /* CRANE_FUZZ_CHECK_H */
