/*
 * Configuration: the keys read by config_ini.c are built into crane_runtime_config_t here, with the
 * checks across keys (craneruntime/config.h).
 */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>  /* cppcheck-suppress misra-c2012-21.6 ; snprintf of the file paths and diagnostics, at start-up only */
#include <stdlib.h>
#include <string.h>

#include "craneruntime/config.h"
#include "craneruntime/wire_limits.h"

#include "config_ini.h"

static void copy_str(char *dst, size_t cap, const char *src)
{
    size_t n = strlen(src);
    if (n >= cap) {
        n = cap - 1U;
    }
    (void)memcpy(dst, src, n);
    dst[n] = '\0';
}

static void check_len(parse_t *ps, key_id_t k, size_t cap)
{
    if (ps->seen[k] && (strlen(ps->str[k]) >= cap)) {
        crane_cfg_error(ps, "%s:%d: [%s] %s: longer than %u characters", ps->file_name[k], (int)ps->line[k],
                  KEYS[k].section, KEYS[k].name, (unsigned)(cap - 1U));
    }
}

static uint32_t cycles_of(double seconds, double period)
{
    return (uint32_t)ceil((seconds / period) - 1e-9);
}

/* The choices were checked by the parser ("zero|brake"); an absent key has the schema's default. */
static crane_hold_t hold_of(const parse_t *ps, key_id_t k)
{
    return (strcmp(crane_cfg_sval(ps, k), "brake") == 0) ? CRANE_HOLD_BRAKE : CRANE_HOLD_ZERO;
}

/* The choices were checked by the parser ("optimal|trapezoid|zv|zvd"). */
static crane_reference_t reference_of(const char *s)
{
    crane_reference_t r = CRANE_REF_OPTIMAL;
    if (strcmp(s, "trapezoid") == 0) {
        r = CRANE_REF_TRAPEZOID;
    } else if (strcmp(s, "zv") == 0) {
        r = CRANE_REF_ZV;
    } else if (strcmp(s, "zvd") == 0) {
        r = CRANE_REF_ZVD;
    } else {
        r = CRANE_REF_OPTIMAL;
    }
    return r;
}

/* A phase time: auto (the parser's CRANE_CFG_AUTO) becomes the program's CRANE_RT_TC_AUTO. */
static double tc_of(double v)
{
    return (v <= CRANE_CFG_AUTO) ? CRANE_RT_TC_AUTO : v; /* every number the key allows is >= its min > 0 */
}

/* A derived default (config/schema.toml): the key's own value when it was set, else the source's. */
static double val_or(const parse_t *ps, key_id_t k, double derived)
{
    return ps->seen[k] ? crane_cfg_val(ps, k) : derived;
}

/* The file a message names for a key that may have kept its default (no line then: 0). */
static const char *file_of(const parse_t *ps, key_id_t k)
{
    return (ps->file_name[k] != NULL) ? ps->file_name[k] : "runtime.ini";
}

static void build_bridge(parse_t *ps, crane_program_config_t *pc)
{
    pc->transfer_machine.bridge.zt = crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_ZT);
    pc->transfer_machine.bridge.m1 = crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_M1);
    pc->transfer_machine.bridge.m = crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_M);
    pc->g = crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_G);
    pc->limits.max[CRANE_LIMIT_SUSPENSION_SPEED] = crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_LIMITS_TROLLEY_SPEED);
    pc->limits.max[CRANE_LIMIT_SUSPENSION_ACCEL] = crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_LIMITS_TROLLEY_ACCEL);
    pc->limits.max[CRANE_LIMIT_DRIVE_FORCE] = crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_LIMITS_DRIVE_FORCE);
    pc->limits.max[CRANE_LIMIT_ROPE_ANGLE] = crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_LIMITS_ROPE_ANGLE);
    pc->limits.max[CRANE_LIMIT_HOIST_SPEED] = crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_LIMITS_HOIST_SPEED);
    pc->limits.max[CRANE_LIMIT_JIB_TORQUE] = 1.0;
    pc->limits.max[CRANE_LIMIT_LEVER_TORQUE] = 1.0;
    pc->hopper_x = val_or(ps, CRANE_CFG_KEY_HOPPER_X, crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_XK));
    pc->hopper_z = val_or(ps, CRANE_CFG_KEY_HOPPER_Z, crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_ZK));
    pc->transfer_tc = tc_of(val_or(ps, CRANE_CFG_KEY_TRANSFER_TC, crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_TC)));
}

static void build_harbour(parse_t *ps, crane_program_config_t *pc)
{
    crane_harbour_params_t *h = &pc->transfer_machine.harbour;
    h->l1 = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_L1);
    h->l2 = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_L2);
    h->lc1 = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_LC1);
    h->lc2 = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_LC2);
    h->m1 = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_M1);
    h->m2 = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_M2);
    h->J_A = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_J_A);
    h->J_c2 = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_J_C2);
    /* pivot A: derived as config/schema.toml describes it (the generated config_schema.c) */
    h->x_A = crane_cfg_harbour_x_A(ps->num);
    h->z_A = crane_cfg_harbour_z_A(ps->num);
    h->tip_height = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_TIP_HEIGHT);
    h->m = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_M);
    h->g = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_G);
    h->phi_min = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_PHI_MIN);
    h->phi_max = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_PHI_MAX);
    h->min_cos_gamma = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_MIN_COS_GAMMA);
    h->m_cw = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_M_CW);
    h->l_cw = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_L_CW);
    /* the choices were checked by the parser ("given|taper") */
    h->jib_inertia = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_HARBOUR_JIB_INERTIA), "taper") == 0) ? CRANE_JIB_INERTIA_TAPER
                                                                                               : CRANE_JIB_INERTIA_GIVEN;
    pc->g = h->g;
    pc->limits.max[CRANE_LIMIT_SUSPENSION_SPEED] = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_LIMITS_SHEAVE_SPEED);
    pc->limits.max[CRANE_LIMIT_SUSPENSION_ACCEL] = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_LIMITS_SHEAVE_ACCEL);
    pc->limits.max[CRANE_LIMIT_JIB_TORQUE] = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_LIMITS_JIB_TORQUE);
    pc->limits.max[CRANE_LIMIT_LEVER_TORQUE] = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_LIMITS_LEVER_TORQUE);
    pc->limits.max[CRANE_LIMIT_ROPE_ANGLE] = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_LIMITS_ROPE_ANGLE);
    pc->limits.max[CRANE_LIMIT_HOIST_SPEED] = crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_LIMITS_HOIST_SPEED);
    pc->limits.max[CRANE_LIMIT_DRIVE_FORCE] = 1.0;
    pc->hopper_x = val_or(ps, CRANE_CFG_KEY_HOPPER_X, crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_XK));
    pc->hopper_z = val_or(ps, CRANE_CFG_KEY_HOPPER_Z, crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_ZK));
    pc->transfer_tc = tc_of(val_or(ps, CRANE_CFG_KEY_TRANSFER_TC, crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_TC)));
}

static void build_runtime(parse_t *ps, crane_runtime_config_t *cfg)
{
    cfg->timebase = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_TIMEBASE), "lockstep") == 0) ? CRANE_TIMEBASE_LOCKSTEP
                                                                              : CRANE_TIMEBASE_REALTIME;
    cfg->lockstep_timeout = crane_cfg_val(ps, CRANE_CFG_KEY_LOCKSTEP_TIMEOUT);
    cfg->rt_priority = (int32_t)crane_cfg_val(ps, CRANE_CFG_KEY_RT_PRIORITY);
    cfg->overrun_fault_cycles = (uint32_t)crane_cfg_val(ps, CRANE_CFG_KEY_OVERRUN_FAULT_CYCLES);
    cfg->heartbeat_cycles = cycles_of(crane_cfg_val(ps, CRANE_CFG_KEY_HEARTBEAT_PERIOD), cfg->program.period);
    if (cfg->heartbeat_cycles < 1U) {
        cfg->heartbeat_cycles = 1U;
    }
    check_len(ps, CRANE_CFG_KEY_INTERFACE, sizeof(cfg->can_interface));
    check_len(ps, CRANE_CFG_KEY_TELEMETRY_CHANNEL, sizeof(cfg->telemetry_channel));
    check_len(ps, CRANE_CFG_KEY_EVENTS_CHANNEL, sizeof(cfg->events_channel));
    check_len(ps, CRANE_CFG_KEY_COMMAND_CHANNEL, sizeof(cfg->command_channel));
    copy_str(cfg->can_interface, sizeof(cfg->can_interface), crane_cfg_sval(ps, CRANE_CFG_KEY_INTERFACE));
    copy_str(cfg->lcm_url, sizeof(cfg->lcm_url), crane_cfg_sval(ps, CRANE_CFG_KEY_URL));
    copy_str(cfg->telemetry_channel, sizeof(cfg->telemetry_channel), crane_cfg_sval(ps, CRANE_CFG_KEY_TELEMETRY_CHANNEL));
    copy_str(cfg->events_channel, sizeof(cfg->events_channel), crane_cfg_sval(ps, CRANE_CFG_KEY_EVENTS_CHANNEL));
    copy_str(cfg->command_channel, sizeof(cfg->command_channel), crane_cfg_sval(ps, CRANE_CFG_KEY_COMMAND_CHANNEL));
    copy_str(cfg->crane_file, sizeof(cfg->crane_file), crane_cfg_sval(ps, CRANE_CFG_KEY_CRANE));
}

/* A torque drive's CiA 402 scale ([can] profile = cia402): the configured effort limit must convert
 * to at most the drive's max torque 0x6072 (itself at most INT16), else the configuration is refused
 * naming the limit and the drive's keys; nothing is clamped in flight. */
static void cia402_scale(parse_t *ps, crane_runtime_config_t *cfg, crane_axis_t axis, double ratio, key_id_t rated,
                         key_id_t max, key_id_t limit, const char *unit)
{
    crane_cia402_scale_t *s = &cfg->cia402_scale[axis];
    int16_t pm = 0;
    const double lim = crane_cfg_val(ps, limit);
    if (crane_cia402_scale_init(s, ratio, crane_cfg_val(ps, rated), (uint32_t)crane_cfg_val(ps, max)) != CRANE_RT_OK) {
        crane_cfg_error(ps, "%s:%d: [%s] %s = %g N m: no CiA 402 torque scale with it (ratio %g)", file_of(ps, rated),
                        (int)ps->line[rated], KEYS[rated].section, KEYS[rated].name, crane_cfg_val(ps, rated), ratio);
    } else if (crane_cia402_per_mille(s, lim, &pm) != CRANE_RT_OK) {
        crane_cfg_error(ps, "%s:%d: [%s] %s = %g %s: is %.0f per-mille of [%s] rated_torque = %g N m, allowed at most "
                        "max_torque = %u per-mille ([can] profile = cia402)", file_of(ps, limit), (int)ps->line[limit],
                        KEYS[limit].section, KEYS[limit].name, lim, unit, 1000.0 * lim / (s->rated_torque * s->ratio),
                        KEYS[rated].section, s->rated_torque, (unsigned)s->max_torque);
    } else {
        /* the limit fits the drive */
    }
}

static void build_cia402(parse_t *ps, crane_runtime_config_t *cfg, bool bridge)
{
    cfg->cia402 = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_PROFILE), "cia402") == 0);
    cfg->cia402_boot_cycles = cycles_of(crane_cfg_val(ps, CRANE_CFG_KEY_CIA402_BOOT_TIMEOUT), cfg->program.period);
    if (cfg->cia402_boot_cycles < 1U) {
        cfg->cia402_boot_cycles = 1U;
    }
    cfg->cia402_enable_cycles = (uint32_t)crane_cfg_val(ps, CRANE_CFG_KEY_CIA402_ENABLE_CYCLES);
    (void)memset(cfg->cia402_scale, 0, sizeof(cfg->cia402_scale));
    if (!cfg->cia402) {
        /* native: the drive sections are not used */
    } else if (bridge) {
        cia402_scale(ps, cfg, CRANE_AXIS_TROLLEY,
                     crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_TROLLEY_DRIVE_GEAR_RATIO) /
                         crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_TROLLEY_DRIVE_RADIUS),
                     CRANE_CFG_KEY_BRIDGE_TROLLEY_DRIVE_RATED_TORQUE, CRANE_CFG_KEY_BRIDGE_TROLLEY_DRIVE_MAX_TORQUE,
                     CRANE_CFG_KEY_BRIDGE_LIMITS_DRIVE_FORCE, "N");
    } else {
        cia402_scale(ps, cfg, CRANE_AXIS_SLEW, crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_JIB_DRIVE_GEAR_RATIO),
                     CRANE_CFG_KEY_HARBOUR_JIB_DRIVE_RATED_TORQUE, CRANE_CFG_KEY_HARBOUR_JIB_DRIVE_MAX_TORQUE,
                     CRANE_CFG_KEY_HARBOUR_LIMITS_JIB_TORQUE, "N m");
        cia402_scale(ps, cfg, CRANE_AXIS_LUFF, crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_LEVER_DRIVE_GEAR_RATIO),
                     CRANE_CFG_KEY_HARBOUR_LEVER_DRIVE_RATED_TORQUE, CRANE_CFG_KEY_HARBOUR_LEVER_DRIVE_MAX_TORQUE,
                     CRANE_CFG_KEY_HARBOUR_LIMITS_LEVER_TORQUE, "N m");
    }
}

/* One polygon key: "x1 z1, x2 z2, ..., x1 z1", optionally in double quotes (as gen_config.py reads
 * it for lib's defaults); "" = none. The shape (closed, simple, not covering an end point) is lib's
 * to check (program_check.c); here only the syntax and the capacity. false: *why says what. */
static bool parse_polygon(const char *text, crane_polygon_t *poly, bool *present, const char **why)
{
    char buf[STR_LEN];
    char *p = buf;
    size_t n;
    bool ok = true;
    copy_str(buf, sizeof(buf), text);
    while (*p == ' ') {
        p++;
    }
    n = strlen(p);
    while ((n > 0U) && (p[n - 1U] == ' ')) {
        n--;
    }
    if ((n >= 2U) && (p[0] == '"') && (p[n - 1U] == '"')) {
        p = &p[1];
        n -= 2U;
    }
    p[n] = '\0';
    poly->count = 0;
    *present = (strspn(p, " ") < n);
    *why = "";
    while (ok && *present && (*p != '\0')) {
        char *end = NULL;
        char *end2 = NULL;
        double x;
        double z = 0.0;
        bool x_ok;
        bool z_ok = false;
        errno = 0;
        x = strtod(p, &end);
        if (errno != 0) {
            x_ok = false;
        } else {
            x_ok = (end != p);
        }
        if (x_ok) {
            errno = 0;
            z = strtod(end, &end2);
            if (errno != 0) {
                z_ok = false;
            } else {
                z_ok = (end2 != end);
            }
        }
        if (!x_ok || !z_ok || (isfinite(x) == 0) || (isfinite(z) == 0)) {
            ok = false;
            *why = "a point is not two finite numbers 'x z'";
        } else if (poly->count >= CRANE_OBSTACLE_POINTS_MAX) {
            ok = false;
            *why = "more points than allowed (at most 9: 8 vertices and the first again)";
        } else {
            poly->x[poly->count] = x;
            poly->z[poly->count] = z;
            poly->count++;
            p = end2;
            while (*p == ' ') {
                p++;
            }
            if (*p == ',') {
                p++;
            } else if (*p != '\0') {
                ok = false;
                *why = "points must be separated by ','";
            } else {
                /* the last point */
            }
        }
    }
    return ok;
}

/* crane.ini [MACHINE.obstacles] of the configured machine into pc->obstacles, numbered in the order
 * lib/ and gen_config.py number them (coaming, hopper_rim; empty keys skipped). */
static void build_obstacles(parse_t *ps, crane_program_config_t *pc, bool bridge)
{
    const key_id_t keys[2] = {bridge ? CRANE_CFG_KEY_BRIDGE_OBSTACLES_COAMING : CRANE_CFG_KEY_HARBOUR_OBSTACLES_COAMING,
                              bridge ? CRANE_CFG_KEY_BRIDGE_OBSTACLES_HOPPER_RIM
                                     : CRANE_CFG_KEY_HARBOUR_OBSTACLES_HOPPER_RIM};
    uint32_t i;
    pc->obstacles.count = 0;
    pc->obstacles.clearance = crane_cfg_val(ps, bridge ? CRANE_CFG_KEY_BRIDGE_OBSTACLES_CLEARANCE
                                                       : CRANE_CFG_KEY_HARBOUR_OBSTACLES_CLEARANCE);
    for (i = 0U; i < 2U; i++) {
        const key_id_t k = keys[i];
        bool present = false;
        const char *why = "";
        crane_polygon_t *poly = &pc->obstacles.polygon[pc->obstacles.count];
        if (!parse_polygon(crane_cfg_sval(ps, k), poly, &present, &why)) {
            crane_cfg_error(ps, "%s:%d: [%s] %s = '%s': %s", ps->file_name[k], (int)ps->line[k], KEYS[k].section,
                            KEYS[k].name, crane_cfg_sval(ps, k), why);
        } else if (present) {
            pc->obstacles.count++;
        } else {
            /* empty: no obstacle */
        }
    }
}

/* lib's diag of an obstacle ("obstacle[k].closed", ...) with the crane.ini key of polygon k. */
static void obstacle_error(parse_t *ps, const crane_diag_t *diag, bool bridge)
{
    const key_id_t keys[2] = {bridge ? CRANE_CFG_KEY_BRIDGE_OBSTACLES_COAMING : CRANE_CFG_KEY_HARBOUR_OBSTACLES_COAMING,
                              bridge ? CRANE_CFG_KEY_BRIDGE_OBSTACLES_HOPPER_RIM
                                     : CRANE_CFG_KEY_HARBOUR_OBSTACLES_HOPPER_RIM};
    int32_t k = -1;
    int32_t seen = 0;
    uint32_t i;
    if (strncmp(diag->field, "obstacle[", 9U) == 0) {
        k = (int32_t)diag->field[9] - (int32_t)'0';
        k = ((k >= 0) && (k < (int32_t)CRANE_OBSTACLES_MAX)) ? k : -1;
    }
    for (i = 0U; i < 2U; i++) {
        const key_id_t key = keys[i];
        if (strspn(crane_cfg_sval(ps, key), " \"") < strlen(crane_cfg_sval(ps, key))) {
            if (seen == k) {
                crane_cfg_error(ps, "%s:%d: [%s] %s: %s = %g: allowed [%g, %g] ([cycle] lift = overlap)",
                                ps->file_name[key], (int)ps->line[key], KEYS[key].section, KEYS[key].name,
                                diag->field, diag->value, diag->min, diag->max);
            }
            seen++;
        }
    }
    if ((k < 0) || (k >= seen)) {
        crane_cfg_error(ps, "crane.ini: obstacles: %s = %g: allowed [%g, %g] ([cycle] lift = overlap)", diag->field,
                        diag->value, diag->min, diag->max);
    }
}

/* Builds the configuration from the parsed values; cross-field checks. */
static void build(parse_t *ps, crane_runtime_config_t *cfg)
{
    crane_program_config_t *pc = &cfg->program;
    const bool bridge = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_KIND), "harbour") != 0);
    crane_diag_t diag = {NULL, 0.0, 0.0, 0.0};
    uint32_t i;
    /* node_id[] order: the axes, then the controller; the values the DBC fixes are the keys' defaults */
    const key_id_t node_keys[(uint32_t)CRANE_AXIS_COUNT + 1U] = {
        CRANE_CFG_KEY_NODE_TROLLEY, CRANE_CFG_KEY_NODE_SLEW, CRANE_CFG_KEY_NODE_LUFF,
        CRANE_CFG_KEY_NODE_HOIST, CRANE_CFG_KEY_NODE_ROPESENS, CRANE_CFG_KEY_NODE_CTRL};
    const double empty_mass = crane_cfg_val(ps, CRANE_CFG_KEY_EMPTY_GRAB_MASS);
    const double full_mass = bridge ? crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_M) : crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_M);

    (void)memset(cfg, 0, sizeof(*cfg));
    pc->kind = bridge ? CRANE_MACHINE_BRIDGE : CRANE_MACHINE_HARBOUR;
    pc->period = crane_cfg_val(ps, CRANE_CFG_KEY_PERIOD);
    pc->transfer_machine.kind = pc->kind;
    if (bridge) {
        build_bridge(ps, pc);
    } else {
        build_harbour(ps, pc);
    }
    pc->return_tc = ps->seen[CRANE_CFG_KEY_RETURN_TC] ? tc_of(crane_cfg_val(ps, CRANE_CFG_KEY_RETURN_TC)) : pc->transfer_tc;
    pc->programme = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_PROGRAMME), "smooth") == 0) ? CRANE_PROGRAMME_SMOOTH
                                                                              : CRANE_PROGRAMME_PAPER;
    pc->utilisation_margin = crane_cfg_val(ps, CRANE_CFG_KEY_UTILISATION_MARGIN);
    pc->lift = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_LIFT), "overlap") == 0) ? CRANE_LIFT_OVERLAP : CRANE_LIFT_PAPER;
    pc->lift = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_LIFT), "cruise") == 0) ? CRANE_LIFT_CRUISE : pc->lift;
    /* 1 s is the paper's unit weights: 0, lib's own path for them (and the only one of programme = paper) */
    pc->time_unit = crane_cfg_val(ps, CRANE_CFG_KEY_TIME_UNIT);
    pc->time_unit = (pc->time_unit <= CRANE_CFG_AUTO) ? CRANE_RT_TIME_UNIT_AUTO
                                                       : ((pc->time_unit == 1.0) ? 0.0 : pc->time_unit);
    if (pc->lift != CRANE_LIFT_PAPER) {
        /* lift = paper never reads them: its behaviour is the same whatever crane.ini's obstacles say */
        build_obstacles(ps, pc, bridge);
    }
    pc->return_machine = pc->transfer_machine;
    if (ps->seen[CRANE_CFG_KEY_EMPTY_GRAB_MASS]) {
        pc->return_machine.bridge.m = empty_mass;
        pc->return_machine.harbour.m = empty_mass;
    }
    pc->end_x[0] = crane_cfg_val(ps, CRANE_CFG_KEY_END_X0);
    pc->end_z[0] = crane_cfg_val(ps, CRANE_CFG_KEY_END_Z0);
    pc->end_x[1] = crane_cfg_val(ps, CRANE_CFG_KEY_END_X1);
    pc->end_z[1] = crane_cfg_val(ps, CRANE_CFG_KEY_END_Z1);
    pc->end_x[2] = crane_cfg_val(ps, CRANE_CFG_KEY_END_X2);
    pc->end_z[2] = crane_cfg_val(ps, CRANE_CFG_KEY_END_Z2);
    pc->dwell_cycles = cycles_of(crane_cfg_val(ps, CRANE_CFG_KEY_DWELL), pc->period);
    pc->handback_cycles = cycles_of(crane_cfg_val(ps, CRANE_CFG_KEY_HANDBACK), pc->period);
    pc->start_tolerance = crane_cfg_val(ps, CRANE_CFG_KEY_START_TOLERANCE);
    pc->rest_speed = crane_cfg_val(ps, CRANE_CFG_KEY_REST_SPEED);
    pc->feedback_timeout_cycles = (uint32_t)crane_cfg_val(ps, CRANE_CFG_KEY_FEEDBACK_TIMEOUT_CYCLES);
    pc->status_timeout_cycles = (uint32_t)crane_cfg_val(ps, CRANE_CFG_KEY_STATUS_TIMEOUT_CYCLES);
    pc->heartbeat_timeout_cycles = (uint32_t)crane_cfg_val(ps, CRANE_CFG_KEY_HEARTBEAT_TIMEOUT_CYCLES);
    pc->ramp_cycles = (uint32_t)crane_cfg_val(ps, CRANE_CFG_KEY_RAMP_CYCLES);
    pc->brake_delay_cycles = (uint32_t)crane_cfg_val(ps, CRANE_CFG_KEY_BRAKE_DELAY_CYCLES);
    pc->reset_timeout_cycles = (uint32_t)crane_cfg_val(ps, CRANE_CFG_KEY_RESET_TIMEOUT_CYCLES);
    pc->force_rate = crane_cfg_val(ps, CRANE_CFG_KEY_FORCE_RATE);
    pc->torque_rate = crane_cfg_val(ps, CRANE_CFG_KEY_TORQUE_RATE);
    pc->hoist_accel = crane_cfg_val(ps, CRANE_CFG_KEY_HOIST_ACCEL);
    pc->hold[CRANE_AXIS_TROLLEY] = hold_of(ps, CRANE_CFG_KEY_TROLLEY_HOLD);
    pc->hold[CRANE_AXIS_SLEW] = hold_of(ps, CRANE_CFG_KEY_SLEW_HOLD);
    pc->hold[CRANE_AXIS_LUFF] = hold_of(ps, CRANE_CFG_KEY_LUFF_HOLD);
    pc->hold[CRANE_AXIS_HOIST] = CRANE_HOLD_BRAKE;
    pc->hold[CRANE_AXIS_ROPESENS] = CRANE_HOLD_ZERO;
    pc->feedback.enabled = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_FEEDBACK), "on") == 0);
    cfg->operator_commands = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_OPERATOR_COMMANDS), "on") == 0);
    cfg->nmt_master = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_NMT_MASTER), "on") == 0);
    cfg->nmt_boot_timeout = crane_cfg_val(ps, CRANE_CFG_KEY_NMT_BOOT_TIMEOUT);
    cfg->emcy_producer = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_EMCY_PRODUCER), "on") == 0);
    cfg->sdo_config = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_SDO_CONFIG), "on") == 0);
    cfg->sdo_timeout = crane_cfg_val(ps, CRANE_CFG_KEY_SDO_TIMEOUT);
    pc->feedback.q_position = crane_cfg_val(ps, CRANE_CFG_KEY_Q_POSITION);
    pc->feedback.q_velocity = crane_cfg_val(ps, CRANE_CFG_KEY_Q_VELOCITY);
    pc->feedback.q_angle = crane_cfg_val(ps, CRANE_CFG_KEY_Q_ANGLE);
    pc->feedback.q_rate = crane_cfg_val(ps, CRANE_CFG_KEY_Q_RATE);
    pc->feedback.r_force = crane_cfg_val(ps, CRANE_CFG_KEY_R_FORCE);
    pc->feedback.angle_noise = crane_cfg_val(ps, CRANE_CFG_KEY_ANGLE_NOISE);
    pc->feedback.force_noise = crane_cfg_val(ps, CRANE_CFG_KEY_FORCE_NOISE);
    pc->feedback.hold_cycles = cycles_of(crane_cfg_val(ps, CRANE_CFG_KEY_HOLD_TIME), pc->period);
    pc->reference = reference_of(crane_cfg_sval(ps, CRANE_CFG_KEY_REFERENCE));
    pc->friction_coeff = crane_cfg_val(ps, CRANE_CFG_KEY_FRICTION_COEFF);
    pc->friction_viscous = crane_cfg_val(ps, CRANE_CFG_KEY_FRICTION_VISCOUS);
    pc->hoist_lag = crane_cfg_val(ps, CRANE_CFG_KEY_HOIST_LAG);
    pc->servo_bandwidth = crane_cfg_val(ps, CRANE_CFG_KEY_SERVO_BANDWIDTH);
    pc->load.supervise = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_LOAD_CELL), "required") == 0);
    pc->load.measured = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_MASS_SOURCE), "measured") == 0);
    pc->load.overload_factor = crane_cfg_val(ps, CRANE_CFG_KEY_OVERLOAD_FACTOR);
    pc->load.change_tolerance = crane_cfg_val(ps, CRANE_CFG_KEY_LOAD_CHANGE_TOLERANCE);
    pc->load.window_cycles = (uint32_t)crane_cfg_val(ps, CRANE_CFG_KEY_LOAD_WINDOW_CYCLES);
    pc->load.stuck_cycles = (uint32_t)crane_cfg_val(ps, CRANE_CFG_KEY_LOAD_STUCK_CYCLES);
    pc->load.wait_cycles = cycles_of(crane_cfg_val(ps, CRANE_CFG_KEY_LOAD_WAIT), pc->period);
    pc->start_window_cycles = cycles_of(crane_cfg_val(ps, CRANE_CFG_KEY_START_WINDOW), pc->period);
    pc->discharge_friction_aware = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_DISCHARGE_HOLD), "friction_aware") == 0);
    pc->feedback.harbour_cascade = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_HARBOUR_SWAY), "cascade") == 0);
    pc->feedback.sway_bandwidth = crane_cfg_val(ps, CRANE_CFG_KEY_SWAY_BANDWIDTH);
    pc->feedback.sway_observer = crane_cfg_val(ps, CRANE_CFG_KEY_SWAY_OBSERVER);
    pc->feedback.sway_latency = crane_cfg_val(ps, CRANE_CFG_KEY_SWAY_LATENCY);
    pc->feedback.harbour_integral = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_HARBOUR_INTEGRAL), "on") == 0);
    pc->feedback.integral_bandwidth = crane_cfg_val(ps, CRANE_CFG_KEY_INTEGRAL_BANDWIDTH);
    pc->feedback.bridge_integral = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_BRIDGE_INTEGRAL), "on") == 0);
    pc->feedback.bridge_integral_bandwidth = crane_cfg_val(ps, CRANE_CFG_KEY_BRIDGE_INTEGRAL_BANDWIDTH);
    build_runtime(ps, cfg);
    build_cia402(ps, cfg, bridge);

    /* cross-field checks, each naming the key and its line */
    for (i = 0U; i <= (uint32_t)CRANE_AXIS_COUNT; i++) {
        const key_id_t k = node_keys[i];
        const uint32_t dbc = (uint32_t)KEYS[k].def;
        cfg->node_id[i] = (uint32_t)crane_cfg_val(ps, k);
        if (cfg->node_id[i] != dbc) {
            crane_cfg_error(ps, "%s:%d: [can] %s = %u: the catalogue (can/crane.dbc) fixes it to %u", file_of(ps, k),
                      (int)ps->line[k], KEYS[k].name, (unsigned)cfg->node_id[i], (unsigned)dbc);
        }
    }
    if (pc->start_window_cycles > CRANE_RT_START_WINDOW_MAX) {
        crane_cfg_error(ps, "%s:%d: [cycle] start_window = %g s: allowed at most %u scans of [runtime] period = %g s (%g s)",
                  file_of(ps, CRANE_CFG_KEY_START_WINDOW), (int)ps->line[CRANE_CFG_KEY_START_WINDOW],
                  crane_cfg_val(ps, CRANE_CFG_KEY_START_WINDOW), (unsigned)CRANE_RT_START_WINDOW_MAX, pc->period,
                  (double)CRANE_RT_START_WINDOW_MAX * pc->period);
    }
    if (ps->seen[CRANE_CFG_KEY_EMPTY_GRAB_MASS] && (empty_mass > full_mass)) {
        crane_cfg_error(ps, "%s:%d: [cycle] empty_grab_mass = %g kg: allowed [1, %g] kg (the full grab's mass m)",
                  ps->file_name[CRANE_CFG_KEY_EMPTY_GRAB_MASS], (int)ps->line[CRANE_CFG_KEY_EMPTY_GRAB_MASS],
                  empty_mass, full_mass);
    }
    if (!bridge && (crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_PHI_MIN) >= crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_PHI_MAX))) {
        crane_cfg_error(ps, "%s:%d: [harbour] phi_min = %g rad: allowed below phi_max = %g rad",
                  ps->file_name[CRANE_CFG_KEY_HARBOUR_PHI_MIN], (int)ps->line[CRANE_CFG_KEY_HARBOUR_PHI_MIN],
                  crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_PHI_MIN), crane_cfg_val(ps, CRANE_CFG_KEY_HARBOUR_PHI_MAX));
    }
    if (pc->load.measured && !pc->load.supervise) {
        crane_cfg_error(ps, "%s:%d: [cycle] mass_source = measured: needs [can] load_cell = required (it is off)",
                  file_of(ps, CRANE_CFG_KEY_MASS_SOURCE), (int)ps->line[CRANE_CFG_KEY_MASS_SOURCE]);
    }
    if (crane_cfg_val(ps, CRANE_CFG_KEY_LOCKSTEP_TIMEOUT) < pc->period) {
        crane_cfg_error(ps, "%s:%d: [runtime] lockstep_timeout = %g s: allowed [%g, 60] s (at least one period)",
                  file_of(ps, CRANE_CFG_KEY_LOCKSTEP_TIMEOUT), (int)ps->line[CRANE_CFG_KEY_LOCKSTEP_TIMEOUT],
                  crane_cfg_val(ps, CRANE_CFG_KEY_LOCKSTEP_TIMEOUT), pc->period);
    }
    if ((ps->errors->count > 0U) || (crane_program_config_check(pc, &diag) == CRANE_RT_OK)) {
        /* reported above, or consistent */
    } else if ((diag.field != NULL) && (strncmp(diag.field, "obstacle", 8U) == 0)) {
        obstacle_error(ps, &diag, bridge);
    } else {
        crane_cfg_error(ps, "configuration: %s = %g inconsistent; allowed [%g, %g]",
                  (diag.field != NULL) ? diag.field : "?", diag.value, diag.min, diag.max);
    }
}

crane_rt_status_t crane_config_load_strings(const char *runtime_text, const char *crane_text,
                                            crane_runtime_config_t *cfg, crane_config_errors_t *errors)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((runtime_text == NULL) || (crane_text == NULL) || (cfg == NULL) || (errors == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        parse_t ps; /* ~90 kB on the caller's stack, once at start-up */
        crane_cfg_reset(&ps, errors);
        crane_cfg_parse_text(&ps, CRANE_CFG_FILE_RUNTIME, "runtime.ini", runtime_text, NULL);
        crane_cfg_parse_text(&ps, CRANE_CFG_FILE_CRANE, "crane.ini", crane_text, NULL);
        crane_cfg_check_required(&ps);
        if (errors->count == 0U) {
            build(&ps, cfg);
        }
        st = (errors->count == 0U) ? CRANE_RT_OK : CRANE_RT_E_CONFIG;
    }
    return st;
}

crane_rt_status_t crane_config_load(const char *path, crane_runtime_config_t *cfg, crane_config_errors_t *errors)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((path == NULL) || (cfg == NULL) || (errors == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        parse_t ps; /* ~90 kB on the caller's stack, once at start-up */
        crane_cfg_reset(&ps, errors);
        crane_cfg_parse_text(&ps, CRANE_CFG_FILE_RUNTIME, path, NULL, path);
        if (ps.seen[CRANE_CFG_KEY_CRANE]) {
            const char *crane = ps.str[CRANE_CFG_KEY_CRANE];
            const char *slash = strrchr(path, (int)'/');
            int dir_len = 0;
            if (slash != NULL) {
                const size_t dir = strlen(path) - strlen(slash);
                dir_len = (int)dir;
            }
            if ((slash == NULL) || (strncmp(crane, "/", 1U) == 0)) {
                (void)snprintf(ps.crane_path, sizeof(ps.crane_path), "%s", crane);
            } else {
                (void)snprintf(ps.crane_path, sizeof(ps.crane_path), "%.*s/%s", dir_len, path, crane);
            }
            crane_cfg_parse_text(&ps, CRANE_CFG_FILE_CRANE, ps.crane_path, NULL, ps.crane_path);
        }
        if (!ps.unreadable[CRANE_CFG_FILE_RUNTIME]) {
            crane_cfg_check_required(&ps);
        }
        if (errors->count == 0U) {
            build(&ps, cfg);
        }
        st = (errors->count == 0U) ? CRANE_RT_OK : CRANE_RT_E_CONFIG;
    }
    return st;
}

crane_rt_status_t crane_config_range(const char *section, const char *name, double *min, double *max)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((section == NULL) || (name == NULL) || (min == NULL) || (max == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        const int32_t i = crane_cfg_find_key(section, name, CRANE_CFG_FILE_RUNTIME);
        if ((i < 0) || (KEYS[i].type == CRANE_CFG_T_STR)) {
            st = CRANE_RT_E_CONFIG;
        } else {
            *min = KEYS[i].min;
            *max = KEYS[i].max;
        }
    }
    return st;
}
