/*
 * Cross smoke test of the runtime's target libraries as tools/run_cross_tests.sh provides them
 * (Debian's target .debs unpacked into the cache root): inih parses, LCM opens its in-process
 * provider. Built with the cross compiler from `pkg-config --cflags --libs lcm inih` and run under
 * qemu-user, so a runtime that needs them will link and load on the target.
 */
#include <ini.h>
#include <lcm/lcm.h>
#include <stdio.h>

static int count_entry(void *user, const char *section, const char *name, const char *value)
{
    (void)section;
    (void)name;
    (void)value;
    ++*(int *)user;
    return 1;
}

int main(void)
{
    int entries = 0;
    int rc = 0;
    if ((ini_parse_string("[bridge]\nzt = 17.0\nm1 = 15000.0\n", count_entry, &entries) != 0) ||
        (entries != 2)) {
        rc = 1;
    } else {
        lcm_t *lcm = lcm_create("memq://");
        if (lcm == NULL) {
            rc = 2;
        } else {
            lcm_destroy(lcm);
            (void)puts("target libraries: inih and LCM OK");
        }
    }
    return rc;
}
