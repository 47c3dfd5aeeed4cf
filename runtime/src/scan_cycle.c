/*
 * One scan cycle (craneruntime/scan_cycle.h): inputs, program, outputs.
 */
#include <stddef.h>

#include "craneruntime/scan_cycle.h"

crane_rt_status_t crane_rt_scan_cycle(crane_canmap_t *map, crane_program_t *program,
                                      const crane_rt_scan_extra_t *extra, crane_program_inputs_t *in,
                                      crane_program_outputs_t *out)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((map == NULL) || (program == NULL) || (extra == NULL) || (in == NULL) || (out == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        /* 1. read inputs: a failed receive leaves the frames missing, which the program handles */
        const crane_rt_status_t rx = crane_canmap_drain(map);
        crane_rt_status_t prog;
        crane_rt_status_t tx;
        crane_operator_cmd_t bus_cmd;
        (void)crane_canmap_take_inputs(map, in);
        /* the host sources' command first, the OperatorCommand of the bus second: a stop of
         * either wins, else the host's stays (docs/RUNTIME.md "Operator commands") */
        bus_cmd = in->cmd;
        in->cmd = extra->cmd;
        if (crane_canmap_merge_command(&in->cmd, &bus_cmd)) {
            map->op.superseded++;
        }
        in->overrun_fault = extra->overrun_fault;
        /* 2. run the program */
        prog = crane_program_step(program, in, out);
        /* 3. write outputs */
        tx = crane_canmap_write(map, out);
        if (rx != CRANE_RT_OK) {
            st = rx;
        } else if (prog != CRANE_RT_OK) {
            st = prog;
        } else {
            st = tx;
        }
    }
    return st;
}
