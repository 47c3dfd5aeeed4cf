/* Test helper shared by the runtime tests that edit the shipped configuration files: reads a whole
 * text file into a fixed buffer (the tests then splice keys into it). Include after <cmocka.h>. */
#ifndef CRANE_TESTS_SHIPPED_TEXT_H
#define CRANE_TESTS_SHIPPED_TEXT_H

#include <stdio.h>

#define TEXT_MAX 65536U

static void read_text(const char *path, char *buf)
{
    FILE *f = fopen(path, "rb");
    size_t n;
    assert_non_null(f);
    n = fread(buf, 1U, TEXT_MAX - 1U, f);
    buf[n] = '\0';
    (void)fclose(f);
    assert_true(n < (TEXT_MAX - 1U));
}

#endif
