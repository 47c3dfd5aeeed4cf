/*
 * crane-offline-loop - the runtime's program and CAN mapping without a kernel CAN bus, for tuning
 * the control law against the Python plant on a host without vcan (tools/offline_loop.py drives it).
 * It is NOT the bench: the bench runs crane-runtime over real vcan (tools/closed_loop.py). This tool
 * runs the same scan cycle (crane_rt_scan_cycle: CAN mapping + program) over the in-memory port, one scan per request,
 * so the plant sees the same frames (codec, E2E, quantisation) in the same lock-step order.
 *
 * Protocol on stdin/stdout, little-endian records of 32 bytes: u32 kind, u32 a, u32 b, u32 c,
 * 8 bytes p, f64 q.
 *   kind 1 FRAME  a = CAN id, b = dlc, p = data           (to the runtime; queued for the next scan)
 *   kind 2 SCAN   a = command kind (crane_cmd_kind_t), b = end point, p = x0 (f64), q = z0
 * Reply to SCAN: kind 3 COUNT a = n frames; n FRAME records (what the runtime sent, SYNC last); one
 * kind 4 STATE record a = phase, b = cause | (event detail + 1) << 8, then 14 f64: force, M_A, M_B, hoist length, hoist speed,
 * correction, ref x, ref z, ref psi, meas x, meas z, t_phase, load-cell mass (0 without one),
 * 1.0 where that mass is the estimate a start would take (load_mass_valid) else 0.0.
 */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "cranecan/can_port.h"
#include "cranecan/can_port_mem.h"
#include "craneruntime/canmap.h"
#include "craneruntime/config.h"
#include "craneruntime/program.h"
#include "craneruntime/scan_cycle.h"

typedef struct {
    uint32_t kind;
    uint32_t a;
    uint32_t b;
    uint32_t c;
    uint8_t p[8];
    double q;
} record_t;

_Static_assert(sizeof(record_t) == 32U, "record layout");

static crane_runtime_config_t g_cfg;
static crane_program_t g_program;
static crane_can_port_t g_port;
static crane_canmap_t g_map;

static int write_record(const record_t *r)
{
    return (fwrite(r, sizeof(*r), 1U, stdout) == 1U) ? 0 : -1;
}

static int scan(const record_t *req, uint64_t cycle)
{
    crane_program_inputs_t in;
    crane_program_outputs_t out;
    crane_can_frame_t frames[64];
    uint32_t n = 0U;
    crane_rt_scan_extra_t extra;
    double x0;
    (void)memcpy(&x0, req->p, sizeof(x0));
    (void)memset(&extra, 0, sizeof(extra));
    extra.cmd.kind = (crane_cmd_kind_t)req->a;
    extra.cmd.end_point = req->b;
    extra.cmd.x0 = x0;
    extra.cmd.z0 = req->q;
    (void)crane_rt_scan_cycle(&g_map, &g_program, &extra, &in, &out);
    while ((n < 64U) && (crane_can_port_mem_take_tx(&g_port, &frames[n]) == CRANE_CAN_OK)) {
        n++;
    }
    record_t r;
    (void)memset(&r, 0, sizeof(r));
    r.kind = 3U;
    r.a = n;
    if (write_record(&r) != 0) {
        return -1;
    }
    for (uint32_t i = 0U; i < n; i++) {
        (void)memset(&r, 0, sizeof(r));
        r.kind = 1U;
        r.a = frames[i].id;
        r.b = frames[i].dlc;
        (void)memcpy(r.p, frames[i].data, 8U);
        if (write_record(&r) != 0) {
            return -1;
        }
    }
    const double v[14] = {out.effort[CRANE_AXIS_TROLLEY], out.effort[CRANE_AXIS_SLEW], out.effort[CRANE_AXIS_LUFF], out.hoist_length,
                          out.hoist_speed, out.fb_correction, out.ref_x, out.ref_z, out.ref_psi,
                          out.meas_x, out.meas_z, out.t_phase, out.load_mass,
                          out.load_mass_valid ? 1.0 : 0.0};
    uint32_t hdr[2] = {(uint32_t)g_program.phase, (uint32_t)g_program.cause | ((uint32_t)(out.event.detail + 1) << 8U)};
    r.kind = 4U;
    if ((fwrite(&r.kind, 4U, 1U, stdout) != 1U) || (fwrite(hdr, 4U, 2U, stdout) != 2U) ||
        (fwrite(v, 8U, 14U, stdout) != 14U)) {
        return -1;
    }
    (void)cycle;
    return (fflush(stdout) == 0) ? 0 : -1;
}

int main(int argc, char **argv)
{
    crane_config_errors_t errors;
    crane_diag_t diag;
    crane_can_filter_t filters[8];
    uint32_t n_filters = 0U;
    if ((argc != 3) || (strcmp(argv[1], "--config") != 0)) {
        (void)fprintf(stderr, "usage: crane-offline-loop --config runtime.ini\n");
        return 2;
    }
    if (crane_config_load(argv[2], &g_cfg, &errors) != CRANE_RT_OK) {
        for (uint32_t i = 0U; (i < errors.count) && (i < CRANE_CFG_ERRORS_MAX); i++) {
            (void)fprintf(stderr, "crane-offline-loop: %s\n", errors.text[i]);
        }
        return 2;
    }
    if (crane_program_init(&g_program, &g_cfg.program, &diag) != CRANE_RT_OK) {
        (void)fprintf(stderr, "crane-offline-loop: configuration: %s = %g, allowed [%g, %g]\n",
                      (diag.field != NULL) ? diag.field : "?", diag.value, diag.min, diag.max);
        return 2;
    }
    if ((crane_canmap_filters(g_program.machine, filters, 8U, &n_filters) != CRANE_RT_OK) ||
        (crane_can_port_open_memory(&g_port, filters, n_filters) != CRANE_CAN_OK) ||
        (crane_canmap_init(&g_map, &g_port, g_program.machine, g_cfg.heartbeat_cycles) != CRANE_RT_OK)) {
        (void)fprintf(stderr, "crane-offline-loop: cannot open the memory port\n");
        return 1;
    }
    if (g_cfg.cia402 && (crane_canmap_set_cia402(&g_map, true, g_cfg.cia402_scale, g_cfg.cia402_boot_cycles,
                                                 g_cfg.cia402_enable_cycles) != CRANE_RT_OK)) {
        (void)fprintf(stderr, "crane-offline-loop: [can] profile = cia402: no torque scale\n");
        return 2;
    }
    uint64_t cycle = 0U;
    record_t r;
    while (fread(&r, sizeof(r), 1U, stdin) == 1U) {
        if (r.kind == 1U) {
            crane_can_frame_t f;
            (void)memset(&f, 0, sizeof(f));
            f.id = r.a;
            f.dlc = (uint8_t)r.b;
            (void)memcpy(f.data, r.p, 8U);
            (void)crane_can_port_mem_inject(&g_port, &f, cycle);
        } else if (r.kind == 2U) {
            if (scan(&r, cycle) != 0) {
                return 1;
            }
            cycle++;
        } else {
            (void)fprintf(stderr, "crane-offline-loop: unknown record kind %u\n", (unsigned)r.kind);
            return 2;
        }
    }
    return 0;
}
