/* E2E (AUTOSAR Profile 11, DATAID_BOTH): CRC-8 SAE J1850 against published values
 * and a bitwise reference, the vectors of the third-party autosar-e2e package, and
 * the receiver's counter check as E2E_P11Check defines it. */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "cranecan/e2e.h"

static const char *vectors_path = NULL;

/* Reference: the CRC defined bit by bit (no table), as in the AUTOSAR SWS. */
static uint8_t ref_crc8(const uint8_t *d, size_t n)
{
    uint8_t crc = 0xFFU;
    for (size_t i = 0U; i < n; i++) {
        crc = (uint8_t)(crc ^ d[i]);
        for (int b = 0; b < 8; b++) {
            const uint8_t shifted = (uint8_t)(crc << 1U);
            crc = ((crc & 0x80U) != 0U) ? (uint8_t)(shifted ^ 0x1DU) : shifted;
        }
    }
    return (uint8_t)(crc ^ 0xFFU);
}

/* Reference of the Profile 11 CRC, bit by bit: register 0x00, data ID lo, hi, then
 * bytes 1..7, no final XOR (what Profile 11's chained Crc_CalculateCRC8 calls reduce to). */
static uint8_t ref_e2e_crc(uint16_t did, const uint8_t *f)
{
    uint8_t buf[9] = { (uint8_t)(did & 0xFFU), (uint8_t)(did >> 8U) };
    (void)memcpy(&buf[2], &f[1], 7U);
    uint8_t crc = 0x00U;
    for (size_t i = 0U; i < 9U; i++) {
        crc = (uint8_t)(crc ^ buf[i]);
        for (int b = 0; b < 8; b++) {
            const uint8_t shifted = (uint8_t)(crc << 1U);
            crc = ((crc & 0x80U) != 0U) ? (uint8_t)(shifted ^ 0x1DU) : shifted;
        }
    }
    return crc;
}

static uint8_t crc_of(const uint8_t *d, size_t n)
{
    uint8_t c = 0U;
    assert_int_equal(crane_crc8_sae_j1850(d, n, &c), CRANE_CAN_OK);
    return c;
}

/* AUTOSAR SWS CRC Library, CRC-8 SAE J1850 check value and example table. */
static void test_crc_published_values(void **state)
{
    (void)state;
    assert_int_equal(crc_of((const uint8_t *)"123456789", 9U), 0x4B);
    const struct { uint8_t d[9]; size_t n; uint8_t crc; } v[] = {
        { { 0x00, 0x00, 0x00, 0x00 }, 4U, 0x59 },
        { { 0xF2, 0x01, 0x83 }, 3U, 0x37 },
        { { 0x0F, 0xAA, 0x00, 0x55 }, 4U, 0x79 },
        { { 0x00, 0xFF, 0x55, 0x11 }, 4U, 0xB8 },
        { { 0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF }, 9U, 0xCB },
        { { 0x92, 0x6B, 0x55 }, 3U, 0x8C },
        { { 0xFF, 0xFF, 0xFF, 0xFF }, 4U, 0x74 },
    };
    for (size_t i = 0U; i < (sizeof(v) / sizeof(v[0])); i++) {
        assert_int_equal(crc_of(v[i].d, v[i].n), v[i].crc);
    }
}

/* The lookup table equals the bitwise definition: every single byte from every
 * register value is covered by all two-byte strings. */
static void test_crc_table_matches_bitwise(void **state)
{
    (void)state;
    for (unsigned a = 0U; a < 256U; a++) {
        for (unsigned b = 0U; b < 256U; b++) {
            const uint8_t d[2] = { (uint8_t)a, (uint8_t)b };
            assert_int_equal(crc_of(d, 2U), ref_crc8(d, 2U));
        }
    }
    assert_int_equal(crc_of(NULL, 0U), ref_crc8(NULL, 0U));
}

static void test_crc_bad_args(void **state)
{
    (void)state;
    uint8_t c = 0U;
    const uint8_t f[8] = { 0 };
    assert_int_equal(crane_crc8_sae_j1850(NULL, 1U, &c), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_crc8_sae_j1850(f, 1U, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_e2e_crc(1U, NULL, 8U, &c), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_e2e_crc(1U, f, 8U, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_e2e_crc(1U, f, 1U, &c), CRANE_CAN_ERR_DLC);
    assert_int_equal(crane_e2e_crc(1U, f, 9U, &c), CRANE_CAN_ERR_DLC);
}

static int hexbytes(const char *s, uint8_t *out, size_t max)
{
    size_t n = 0U;
    if (strcmp(s, "-") == 0) {
        return 0;
    }
    while ((s[0] != '\0') && (s[1] != '\0') && (n < max)) {
        unsigned v = 0U;
        if (sscanf(s, "%2x", &v) != 1) {
            return -1;
        }
        out[n++] = (uint8_t)v;
        s += 2;
    }
    return (int)n;
}

/* Vectors: expected values from the third-party autosar-e2e package
 * (tests/can/vectors/make_vectors.py). */
static void test_shared_vectors(void **state)
{
    (void)state;
    assert_non_null(vectors_path);
    FILE *fp = fopen(vectors_path, "r");
    assert_non_null(fp);
    char line[512];
    int n_crc = 0;
    int n_e2e = 0;
    int n_bad = 0;
    int n_wrap = 0;
    int last_counter = -1;
    while (fgets(line, sizeof(line), fp) != NULL) {
        char a[128], b[128], c[128], d[128];
        if (strncmp(line, "crc8 ", 5U) == 0) {
            assert_int_equal(sscanf(line, "crc8 %127s %127s", a, b), 2);
            uint8_t data[64];
            const int n = hexbytes(a, data, sizeof(data));
            assert_true(n >= 0);
            assert_int_equal(crc_of(data, (size_t)n), (uint8_t)strtoul(b, NULL, 16));
            n_crc++;
        } else if (strncmp(line, "e2e ", 4U) == 0) {
            unsigned counter = 0U;
            assert_int_equal(sscanf(line, "e2e %127s %u %127s %127s", a, &counter, c, d), 4);
            const uint16_t did = (uint16_t)strtoul(a, NULL, 16);
            uint8_t in[8], want[8];
            assert_int_equal(hexbytes(c, in, 8U), 8);
            assert_int_equal(hexbytes(d, want, 8U), 8);
            assert_true(counter <= CRANE_E2E_MAX_COUNTER);
            crane_e2e_tx_state_t tx = { (uint8_t)counter };
            assert_int_equal(crane_e2e_protect(&tx, did, in, 8U), CRANE_CAN_OK);
            assert_memory_equal(in, want, 8U);
            assert_int_equal(tx.counter, (counter + 1U) % 15U);
            /* in sequence after its predecessor (mod 15), with no loss tolerated */
            crane_e2e_rx_state_t rx;
            (void)crane_e2e_rx_init(&rx);
            rx.last_counter = (uint8_t)((counter + 14U) % 15U);
            const crane_e2e_config_t cfg = { 1U, 3U };
            crane_e2e_status_t st = CRANE_E2E_NO_NEW_DATA;
            assert_int_equal(crane_e2e_check(&rx, &cfg, did, want, 8U, &st), CRANE_CAN_OK);
            assert_int_equal(st, CRANE_E2E_OK);
            assert_int_equal(rx.lost, 0);
            if ((last_counter == 14) && (counter == 0U)) {
                n_wrap++;
            }
            last_counter = (int)counter;
            n_e2e++;
        } else if (strncmp(line, "bad ", 4U) == 0) {
            assert_int_equal(sscanf(line, "bad %127s %127s", a, c), 2);
            const uint16_t did = (uint16_t)strtoul(a, NULL, 16);
            uint8_t frame[8];
            assert_int_equal(hexbytes(c, frame, 8U), 8);
            for (uint8_t last = 0U; last <= CRANE_E2E_MAX_COUNTER; last++) {
                crane_e2e_rx_state_t rx;
                (void)crane_e2e_rx_init(&rx);
                rx.last_counter = last;
                const crane_e2e_config_t cfg = { 14U, 3U };
                crane_e2e_status_t st = CRANE_E2E_OK;
                assert_int_equal(crane_e2e_check(&rx, &cfg, did, frame, 8U, &st), CRANE_CAN_OK);
                assert_int_equal(st, CRANE_E2E_WRONG_CRC);
                assert_int_equal(rx.last_counter, last); /* state kept */
            }
            n_bad++;
        } else {
            /* comment */
        }
    }
    (void)fclose(fp);
    assert_true(n_crc >= 40);
    assert_true(n_e2e >= 14 * 16);
    assert_true(n_bad >= 14 * 9);
    assert_true(n_wrap >= 14); /* the wrap 14 -> 0 of every protected message */
}

/* The E2E CRC equals the bitwise Profile 11 definition for every data ID byte pair
 * against a few payloads, and every frame with counter 15 is rejected even with
 * the CRC computed over it. */
static void test_e2e_crc_matches_bitwise_and_counter_15(void **state)
{
    (void)state;
    uint8_t f[8] = { 0, 0x3A, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66 };
    for (unsigned did = 0U; did < 0x10000U; did += 0x0101U) {
        for (unsigned k = 0U; k < 4U; k++) {
            f[3] = (uint8_t)(k * 0x45U);
            uint8_t crc = 0U;
            assert_int_equal(crane_e2e_crc((uint16_t)did, f, 8U, &crc), CRANE_CAN_OK);
            assert_int_equal(crc, ref_e2e_crc((uint16_t)did, f));
        }
    }
    uint8_t g[8] = { 0, 0x5F, 1, 2, 3, 4, 5, 6 }; /* counter nibble 15 */
    g[0] = ref_e2e_crc(0x1202U, g);
    crane_e2e_rx_state_t rx;
    (void)crane_e2e_rx_init(&rx);
    const crane_e2e_config_t cfg = { 14U, 3U };
    crane_e2e_status_t st = CRANE_E2E_OK;
    assert_int_equal(crane_e2e_check(&rx, &cfg, 0x1202U, g, 8U, &st), CRANE_CAN_OK);
    assert_int_equal(st, CRANE_E2E_WRONG_CRC);
    assert_int_equal(rx.last_counter, CRANE_E2E_MAX_COUNTER);
}

/* E2E_P11Check's counter rule for every (reference, received, window) triple:
 * delta = (received - reference) mod 15; 0 REPEATED, 1 OK, 2..max OK with delta-1
 * lost (OKSOMELOST), beyond WRONG_SEQUENCE; every CRC-valid frame becomes the
 * reference. Written from the profile's definition, not from the code's loop. */
static void test_p11_counter_window(void **state)
{
    (void)state;
    for (uint8_t max = 1U; max <= 14U; max++) {
        const crane_e2e_config_t cfg = { max, 200U };
        for (uint8_t ref = 0U; ref <= 14U; ref++) {
            for (uint8_t got = 0U; got <= 14U; got++) {
                const unsigned delta = (got >= ref) ? (unsigned)(got - ref) : (unsigned)(15U + got - ref);
                crane_e2e_tx_state_t tx = { got };
                uint8_t f[8] = { 0, 0x90, 7, 6, 5, 4, 3, 2 };
                assert_int_equal(crane_e2e_protect(&tx, 0x1305U, f, 8U), CRANE_CAN_OK);
                crane_e2e_rx_state_t rx;
                (void)crane_e2e_rx_init(&rx);
                rx.last_counter = ref;
                crane_e2e_status_t st = CRANE_E2E_NO_NEW_DATA;
                assert_int_equal(crane_e2e_check(&rx, &cfg, 0x1305U, f, 8U, &st), CRANE_CAN_OK);
                if (delta == 0U) {
                    assert_int_equal(st, CRANE_E2E_REPEATED);
                } else if (delta <= max) {
                    assert_int_equal(st, CRANE_E2E_OK);
                    assert_int_equal(rx.lost, delta - 1U);
                } else {
                    assert_int_equal(st, CRANE_E2E_WRONG_SEQUENCE);
                }
                assert_int_equal(rx.last_counter, got);
            }
        }
    }
}

/* E2E_P11CheckInit: the reference is 14, so a sender starting at 0 is in sequence
 * from its first frame; one starting elsewhere costs what its distance costs. */
static void test_p11_initial_state(void **state)
{
    (void)state;
    const crane_e2e_config_t cfg = { 2U, 3U };
    const struct { uint8_t first; crane_e2e_status_t want; uint8_t lost; } v[] = {
        { 0U, CRANE_E2E_OK, 0U }, { 1U, CRANE_E2E_OK, 1U }, { 2U, CRANE_E2E_WRONG_SEQUENCE, 0U },
        { 14U, CRANE_E2E_REPEATED, 0U },
    };
    for (size_t i = 0U; i < (sizeof(v) / sizeof(v[0])); i++) {
        crane_e2e_rx_state_t rx;
        assert_int_equal(crane_e2e_rx_init(&rx), CRANE_CAN_OK);
        assert_int_equal(rx.last_counter, CRANE_E2E_MAX_COUNTER);
        crane_e2e_tx_state_t tx = { v[i].first };
        uint8_t f[8] = { 0 };
        assert_int_equal(crane_e2e_protect(&tx, 0x1102U, f, 8U), CRANE_CAN_OK);
        crane_e2e_status_t st = CRANE_E2E_NO_NEW_DATA;
        assert_int_equal(crane_e2e_check(&rx, &cfg, 0x1102U, f, 8U, &st), CRANE_CAN_OK);
        assert_int_equal(st, v[i].want);
        if (st == CRANE_E2E_OK) {
            assert_int_equal(rx.lost, v[i].lost);
        }
    }
}

static const crane_e2e_config_t CFG1 = { 1U, 3U }; /* no loss tolerated */

static crane_e2e_status_t check(crane_e2e_rx_state_t *rx, const crane_e2e_config_t *cfg, uint16_t did,
                                const uint8_t *f)
{
    crane_e2e_status_t st = CRANE_E2E_OK;
    assert_int_equal(crane_e2e_check(rx, cfg, did, f, 8U, &st), CRANE_CAN_OK);
    return st;
}

static void make(crane_e2e_tx_state_t *tx, uint16_t did, uint8_t *f, uint8_t fill)
{
    for (int i = 0; i < 8; i++) {
        f[i] = (uint8_t)(fill + i);
    }
    assert_int_equal(crane_e2e_protect(tx, did, f, 8U), CRANE_CAN_OK);
}

static void test_protect_keeps_high_nibble(void **state)
{
    (void)state;
    crane_e2e_tx_state_t tx = { 5U };
    uint8_t f[8] = { 0, 0xA7, 1, 2, 3, 4, 5, 6 };
    assert_int_equal(crane_e2e_protect(&tx, 0x1234U, f, 8U), CRANE_CAN_OK);
    assert_int_equal(f[1], 0xA5);
    uint8_t crc = 0U;
    assert_int_equal(crane_e2e_crc(0x1234U, f, 8U, &crc), CRANE_CAN_OK);
    assert_int_equal(f[0], crc);
    assert_int_equal(crane_e2e_protect(NULL, 1U, f, 8U), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_e2e_protect(&tx, 1U, NULL, 8U), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_e2e_protect(&tx, 1U, f, 1U), CRANE_CAN_ERR_DLC);
    assert_int_equal(crane_e2e_protect(&tx, 1U, f, 9U), CRANE_CAN_ERR_DLC);
    assert_int_equal(crane_e2e_tx_init(NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_e2e_rx_init(NULL), CRANE_CAN_ERR_NULL);
}

static void test_sequence_and_wrap(void **state)
{
    (void)state;
    crane_e2e_tx_state_t tx = { 0U };
    crane_e2e_rx_state_t rx;
    (void)crane_e2e_rx_init(&rx);
    uint8_t f[8];
    for (int i = 0; i < 40; i++) { /* more than two wraps of the counter 0..14 */
        make(&tx, 0x1202U, f, (uint8_t)i);
        assert_int_equal(f[1] & 0x0FU, (unsigned)i % 15U);
        assert_int_equal(check(&rx, &CFG1, 0x1202U, f), CRANE_E2E_OK);
        assert_int_equal(rx.lost, 0);
    }
}

static void test_repeated(void **state)
{
    (void)state;
    crane_e2e_tx_state_t tx = { 0U };
    crane_e2e_rx_state_t rx;
    (void)crane_e2e_rx_init(&rx);
    uint8_t f[8];
    make(&tx, 0x1202U, f, 1U);
    assert_int_equal(check(&rx, &CFG1, 0x1202U, f), CRANE_E2E_OK);
    assert_int_equal(check(&rx, &CFG1, 0x1202U, f), CRANE_E2E_REPEATED);
    make(&tx, 0x1202U, f, 2U);
    assert_int_equal(check(&rx, &CFG1, 0x1202U, f), CRANE_E2E_OK);
}

static void test_gap_allowed_and_wrong_sequence(void **state)
{
    (void)state;
    const crane_e2e_config_t cfg3 = { 3U, 3U }; /* up to two lost frames */
    crane_e2e_tx_state_t tx = { 0U };
    crane_e2e_rx_state_t rx;
    (void)crane_e2e_rx_init(&rx);
    uint8_t f[8];
    make(&tx, 7U, f, 0U);
    assert_int_equal(check(&rx, &cfg3, 7U, f), CRANE_E2E_OK);
    make(&tx, 7U, f, 0U); /* lost */
    make(&tx, 7U, f, 0U); /* lost */
    make(&tx, 7U, f, 0U);
    assert_int_equal(check(&rx, &cfg3, 7U, f), CRANE_E2E_OK);
    assert_int_equal(rx.lost, 2);
    for (int i = 0; i < 3; i++) {
        make(&tx, 7U, f, 0U); /* three lost: delta 4 > 3 */
    }
    make(&tx, 7U, f, 0U);
    assert_int_equal(check(&rx, &cfg3, 7U, f), CRANE_E2E_WRONG_SEQUENCE);
    make(&tx, 7U, f, 0U); /* the counter was adopted: consecutive again */
    assert_int_equal(check(&rx, &cfg3, 7U, f), CRANE_E2E_OK);
    /* With max_delta 1 a single lost frame is already a wrong sequence. */
    make(&tx, 7U, f, 0U);
    make(&tx, 7U, f, 0U);
    assert_int_equal(check(&rx, &CFG1, 7U, f), CRANE_E2E_WRONG_SEQUENCE);
}

static void test_wrong_crc_keeps_state(void **state)
{
    (void)state;
    crane_e2e_tx_state_t tx = { 0U };
    crane_e2e_rx_state_t rx;
    (void)crane_e2e_rx_init(&rx);
    uint8_t f[8];
    make(&tx, 0x1105U, f, 3U);
    assert_int_equal(check(&rx, &CFG1, 0x1105U, f), CRANE_E2E_OK);
    make(&tx, 0x1105U, f, 4U);
    uint8_t bad[8];
    (void)memcpy(bad, f, 8U);
    bad[5] ^= 0x10U;
    assert_int_equal(check(&rx, &CFG1, 0x1105U, bad), CRANE_E2E_WRONG_CRC);
    assert_int_equal(check(&rx, &CFG1, 0x1105U, f), CRANE_E2E_OK); /* same counter, now intact */
}

/* A frame sent under one message's data ID fails under another's. */
static void test_masquerade(void **state)
{
    (void)state;
    const uint16_t ids[] = { 0x1001U, 0x1102U, 0x1103U, 0x1104U, 0x1105U, 0x1202U, 0x1203U, 0x1204U,
                             0x1205U, 0x1206U, 0x1302U, 0x1303U, 0x1304U, 0x1305U };
    const size_t n = sizeof(ids) / sizeof(ids[0]);
    for (size_t i = 0U; i < n; i++) {
        for (size_t j = 0U; j < n; j++) {
            if (i == j) {
                continue;
            }
            crane_e2e_tx_state_t tx = { 0U };
            crane_e2e_rx_state_t rx;
            (void)crane_e2e_rx_init(&rx);
            uint8_t f[8];
            make(&tx, ids[i], f, (uint8_t)(i * 16U + j));
            assert_int_equal(check(&rx, &CFG1, ids[j], f), CRANE_E2E_WRONG_CRC);
        }
    }
}

/* Why these are guaranteed: 0x11D is a primitive polynomial, so the CRC has
 * Hamming distance 3 for codewords up to 255 bits (ours: 16 data-ID bits + 56
 * payload bits + 8 CRC bits = 80): every 1- and 2-bit error anywhere in the
 * frame is detected. And any CRC of degree 8 detects every burst of up to 8 bits
 * in the message (bytes 1..7, taken MSB first as the CRC reads them). */
static bool detected(const uint8_t *f, const uint8_t *g)
{
    crane_e2e_rx_state_t rx;
    (void)crane_e2e_rx_init(&rx);
    (void)f;
    return check(&rx, &CFG1, 0x1206U, g) == CRANE_E2E_WRONG_CRC;
}

static void flip(uint8_t *g, unsigned bit)
{
    g[bit / 8U] ^= (uint8_t)(1U << (bit % 8U));
}

static void test_bit_errors_detected(void **state)
{
    (void)state;
    crane_e2e_tx_state_t tx = { 9U };
    uint8_t f[8];
    make(&tx, 0x1206U, f, 0x5AU);
    for (unsigned i = 0U; i < 64U; i++) {
        uint8_t g[8];
        (void)memcpy(g, f, 8U);
        flip(g, i);
        assert_true(detected(f, g));
        for (unsigned j = i + 1U; j < 64U; j++) {
            uint8_t h[8];
            (void)memcpy(h, g, 8U);
            flip(h, j);
            assert_true(detected(f, h));
        }
    }
    for (unsigned start = 0U; start < 56U; start++) {
        for (unsigned len = 1U; (len <= 8U) && ((start + len) <= 56U); len++) {
            const unsigned inner = (len > 2U) ? (1U << (len - 2U)) : 1U;
            for (unsigned pattern = 0U; pattern < inner; pattern++) {
                uint8_t g[8];
                (void)memcpy(g, f, 8U);
                for (unsigned b = 0U; b < len; b++) {
                    const bool edge = (b == 0U) || (b == (len - 1U));
                    const bool set = edge || (((pattern >> (b - 1U)) & 1U) != 0U);
                    if (set) {
                        const unsigned k = start + b; /* MSB-first bit index in bytes 1..7 */
                        g[1U + (k / 8U)] ^= (uint8_t)(0x80U >> (k % 8U));
                    }
                }
                assert_true(detected(f, g));
            }
        }
    }
}

static void test_no_new_data_and_resync(void **state)
{
    (void)state;
    crane_e2e_tx_state_t tx = { 0U };
    crane_e2e_rx_state_t rx;
    (void)crane_e2e_rx_init(&rx);
    crane_e2e_status_t st = CRANE_E2E_OK;
    uint8_t f[8];
    make(&tx, 1U, f, 0U);
    assert_int_equal(check(&rx, &CFG1, 1U, f), CRANE_E2E_OK);
    for (int i = 0; i < 3; i++) { /* max_no_new_data = 3: still synced */
        assert_int_equal(crane_e2e_check(&rx, &CFG1, 1U, NULL, 0U, &st), CRANE_CAN_OK);
        assert_int_equal(st, CRANE_E2E_NO_NEW_DATA);
    }
    assert_int_equal(rx.last_counter, 0);
    tx.counter = 0U; /* the sender restarted: within the limit that is a repetition */
    make(&tx, 1U, f, 0U);
    crane_e2e_rx_state_t copy = rx;
    assert_int_equal(check(&copy, &CFG1, 1U, f), CRANE_E2E_REPEATED);
    assert_int_equal(crane_e2e_check(&rx, &CFG1, 1U, NULL, 0U, &st), CRANE_CAN_OK); /* 4th: re-initialised */
    assert_int_equal(rx.last_counter, CRANE_E2E_MAX_COUNTER);
    assert_int_equal(check(&rx, &CFG1, 1U, f), CRANE_E2E_OK); /* restart accepted */
    /* A sender that kept counting while the link was down costs one frame. */
    tx.counter = 9U;
    make(&tx, 1U, f, 0U);
    assert_int_equal(check(&rx, &CFG1, 1U, f), CRANE_E2E_WRONG_SEQUENCE);
    make(&tx, 1U, f, 0U);
    assert_int_equal(check(&rx, &CFG1, 1U, f), CRANE_E2E_OK);
}

static void test_check_bad_args(void **state)
{
    (void)state;
    crane_e2e_rx_state_t rx;
    (void)crane_e2e_rx_init(&rx);
    crane_e2e_status_t st = CRANE_E2E_OK;
    const uint8_t f[8] = { 0 };
    const crane_e2e_config_t bad0 = { 0U, 3U };
    const crane_e2e_config_t bad15 = { 15U, 3U }; /* the window must stay below the modulus */
    assert_int_equal(crane_e2e_check(NULL, &CFG1, 1U, f, 8U, &st), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_e2e_check(&rx, NULL, 1U, f, 8U, &st), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_e2e_check(&rx, &CFG1, 1U, f, 8U, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_e2e_check(&rx, &bad0, 1U, f, 8U, &st), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_e2e_check(&rx, &bad15, 1U, f, 8U, &st), CRANE_CAN_ERR_ARG);
    rx.last_counter = 15U; /* corrupt state */
    assert_int_equal(crane_e2e_check(&rx, &CFG1, 1U, f, 8U, &st), CRANE_CAN_ERR_ARG);
    (void)crane_e2e_rx_init(&rx);
    crane_e2e_tx_state_t tx = { 15U };
    uint8_t g[8] = { 0xAAU, 0x55U };
    assert_int_equal(crane_e2e_protect(&tx, 1U, g, 8U), CRANE_CAN_ERR_ARG);
    assert_int_equal(g[0], 0xAAU); /* frame untouched */
    assert_int_equal(g[1], 0x55U);
    assert_int_equal(crane_e2e_check(&rx, &CFG1, 1U, f, 1U, &st), CRANE_CAN_ERR_DLC);
    assert_int_equal(crane_e2e_check(&rx, &CFG1, 1U, f, 9U, &st), CRANE_CAN_ERR_DLC);
    assert_string_equal(crane_e2e_status_name(CRANE_E2E_WRONG_SEQUENCE), "WRONG_SEQUENCE");
    assert_string_equal(crane_e2e_status_name((crane_e2e_status_t)99), "INVALID");
}

int main(int argc, char **argv)
{
    vectors_path = (argc > 1) ? argv[1] : NULL;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc_published_values),
        cmocka_unit_test(test_crc_table_matches_bitwise),
        cmocka_unit_test(test_crc_bad_args),
        cmocka_unit_test(test_shared_vectors),
        cmocka_unit_test(test_e2e_crc_matches_bitwise_and_counter_15),
        cmocka_unit_test(test_p11_counter_window),
        cmocka_unit_test(test_p11_initial_state),
        cmocka_unit_test(test_protect_keeps_high_nibble),
        cmocka_unit_test(test_sequence_and_wrap),
        cmocka_unit_test(test_repeated),
        cmocka_unit_test(test_gap_allowed_and_wrong_sequence),
        cmocka_unit_test(test_wrong_crc_keeps_state),
        cmocka_unit_test(test_masquerade),
        cmocka_unit_test(test_bit_errors_detected),
        cmocka_unit_test(test_no_new_data_and_resync),
        cmocka_unit_test(test_check_bad_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
