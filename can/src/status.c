/* Status-code names and the catalogue lookup. */
#include <stddef.h>

#include "cranecan/catalogue.h"
#include "cranecan/status.h"

const char *crane_can_strerror(int32_t status)
{
    const char *name;
    switch (status) {
    case CRANE_CAN_OK: name = "CRANE_CAN_OK"; break;
    case CRANE_CAN_ERR_NULL: name = "CRANE_CAN_ERR_NULL"; break;
    case CRANE_CAN_ERR_ARG: name = "CRANE_CAN_ERR_ARG"; break;
    case CRANE_CAN_ERR_UNKNOWN_ID: name = "CRANE_CAN_ERR_UNKNOWN_ID"; break;
    case CRANE_CAN_ERR_DLC: name = "CRANE_CAN_ERR_DLC"; break;
    case CRANE_CAN_ERR_FORMAT: name = "CRANE_CAN_ERR_FORMAT"; break;
    case CRANE_CAN_ERR_RANGE: name = "CRANE_CAN_ERR_RANGE"; break;
    case CRANE_CAN_ERR_E2E_CRC: name = "CRANE_CAN_ERR_E2E_CRC"; break;
    case CRANE_CAN_ERR_E2E_REPEATED: name = "CRANE_CAN_ERR_E2E_REPEATED"; break;
    case CRANE_CAN_ERR_E2E_SEQUENCE: name = "CRANE_CAN_ERR_E2E_SEQUENCE"; break;
    case CRANE_CAN_ERR_WRONG_MESSAGE: name = "CRANE_CAN_ERR_WRONG_MESSAGE"; break;
    case CRANE_CAN_ERR_SYS: name = "CRANE_CAN_ERR_SYS"; break;
    case CRANE_CAN_ERR_AGAIN: name = "CRANE_CAN_ERR_AGAIN"; break;
    case CRANE_CAN_ERR_TX_FULL: name = "CRANE_CAN_ERR_TX_FULL"; break;
    case CRANE_CAN_ERR_BUS_OFF: name = "CRANE_CAN_ERR_BUS_OFF"; break;
    case CRANE_CAN_ERR_CLOSED: name = "CRANE_CAN_ERR_CLOSED"; break;
    case CRANE_CAN_ERR_IFNAME: name = "CRANE_CAN_ERR_IFNAME"; break;
    default: name = "unknown"; break;
    }
    return name;
}

int32_t crane_catalogue_find(uint32_t id, crane_msg_t *msg)
{
    if (msg == NULL) {
        return CRANE_CAN_ERR_NULL;
    }
    /* Binary search over the generated table, sorted by identifier (the generator
     * asserts it): O(log n) and no hash table to keep in sync. */
    uint32_t lo = 0U;
    uint32_t hi = (uint32_t)CRANE_MSG_COUNT;
    while (lo < hi) {
        const uint32_t mid = lo + ((hi - lo) / 2U);
        if (crane_catalogue[mid].id < id) {
            lo = mid + 1U;
        } else {
            hi = mid;
        }
    }
    int32_t rc = CRANE_CAN_ERR_UNKNOWN_ID;
    if ((lo < (uint32_t)CRANE_MSG_COUNT) && (crane_catalogue[lo].id == id)) {
        *msg = (crane_msg_t)lo;
        rc = CRANE_CAN_OK;
    }
    return rc;
}

const crane_msg_info_t *crane_catalogue_info(crane_msg_t msg)
{
    const crane_msg_info_t *info = NULL;
    if (((int32_t)msg >= 0) && ((int32_t)msg < (int32_t)CRANE_MSG_COUNT)) {
        info = &crane_catalogue[msg];
    }
    return info;
}
