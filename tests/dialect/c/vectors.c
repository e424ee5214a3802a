/*
 * Shapeshifter dialect test vectors, C side (driven by tests/test_dialect_c.py).
 *
 * Built against mavlink_dialect/generated/c/shapeshifter/mavlink.h (the headers mavgen made from
 * shapeshifter.xml). Reads one request per line on stdin and answers one line on stdout:
 *
 *   pack SYSID COMPID SEQ MSGNAME V1 V2 ...
 *       Packs MSGNAME (a dialect message or COMMAND_LONG) with the values in the XML's field
 *       order (arrays flattened), integers in decimal, floats in any strtod syntax (the test sends
 *       C99 hex floats such as 0x1.8p+3, so no decimal rounding is involved, or "nan").
 *       Answer: "frame HEX" (the MAVLink 2 frame, lower-case hex).
 *
 *   decode HEX
 *       Parses the frame byte by byte with mavlink_parse_char (CRC and CRC_EXTRA checked).
 *       Answer: "msg NAME SYSID COMPID SEQ field=value ..." in the XML's field order, arrays
 *       as v1,v2,...; floats as %a hex floats ("nan" for NaN).
 *
 * A request that cannot be served (unknown message, value out of range, bad hex, bad CRC) gets
 * "error REASON" and the program goes on with the next line; the exit status is the number of
 * errors (capped at 100), so a caller cannot miss one.
 */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "shapeshifter/mavlink.h"

#define MAX_LINE 8192

static char *next_token(char **cursor)
{
    char *s = *cursor;
    while (*s == ' ' || *s == '\t') {
        s++;
    }
    if (*s == '\0' || *s == '\n' || *s == '\r') {
        return NULL;
    }
    char *start = s;
    while (*s != '\0' && *s != ' ' && *s != '\t' && *s != '\n' && *s != '\r') {
        s++;
    }
    if (*s != '\0') {
        *s++ = '\0';
    }
    *cursor = s;
    return start;
}

/* An unsigned integer token in [0, max]; sets *ok = 0 (and leaves it so) on any problem. */
static uint64_t take_u(char **cursor, uint64_t max, int *ok)
{
    char *tok = next_token(cursor);
    if (tok == NULL || tok[0] == '-') {
        *ok = 0;
        return 0;
    }
    errno = 0;
    char *end = NULL;
    unsigned long long v = strtoull(tok, &end, 10);
    if (errno != 0 || end == tok || *end != '\0' || v > max) {
        *ok = 0;
        return 0;
    }
    return (uint64_t)v;
}

static float take_f(char **cursor, int *ok)
{
    char *tok = next_token(cursor);
    if (tok == NULL) {
        *ok = 0;
        return 0.0f;
    }
    char *end = NULL;
    double v = strtod(tok, &end);
    if (end == tok || *end != '\0') {
        *ok = 0;
        return 0.0f;
    }
    return (float)v;
}

static void print_f(const char *name, float v)
{
    if (isnan(v)) {
        printf(" %s=nan", name);
    } else {
        printf(" %s=%a", name, (double)v);
    }
}

static void print_f_array(const char *name, const float *v, int n)
{
    printf(" %s=", name);
    for (int i = 0; i < n; i++) {
        if (isnan(v[i])) {
            printf("%snan", i ? "," : "");
        } else {
            printf("%s%a", i ? "," : "", (double)v[i]);
        }
    }
}

static void print_u8_array(const char *name, const uint8_t *v, int n)
{
    printf(" %s=", name);
    for (int i = 0; i < n; i++) {
        printf("%s%u", i ? "," : "", (unsigned)v[i]);
    }
}

static void print_header(const char *name, const mavlink_message_t *m)
{
    printf("msg %s %u %u %u", name, (unsigned)m->sysid, (unsigned)m->compid, (unsigned)m->seq);
}

/* Packs one message from the value tokens; returns 0 and fills msg, or -1 with *why set. */
static int pack(const char *name, char **cur, uint8_t sysid, uint8_t compid, mavlink_message_t *msg,
                const char **why)
{
    int ok = 1;
    if (strcmp(name, "SHAPESHIFTER_DOCK_STATUS") == 0) {
        uint64_t time_usec = take_u(cur, UINT64_MAX, &ok);
        uint8_t pem_state[2], contact[2];
        float force[2];
        for (int i = 0; i < 2; i++) pem_state[i] = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        for (int i = 0; i < 2; i++) contact[i] = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        for (int i = 0; i < 2; i++) force[i] = take_f(cur, &ok);
        uint8_t partner = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        uint8_t docked = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        uint8_t pose = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        if (ok) {
            mavlink_msg_shapeshifter_dock_status_pack(sysid, compid, msg, time_usec, pem_state, contact,
                                                      force, partner, docked, pose);
        }
    } else if (strcmp(name, "SHAPESHIFTER_CONFIGURATION") == 0) {
        uint64_t time_usec = take_u(cur, UINT64_MAX, &ok);
        uint8_t configuration = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        uint8_t imu = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        uint8_t base = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        uint8_t top = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        uint8_t link_ok = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        uint8_t stop = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        float rolled = take_f(cur, &ok);
        uint8_t cobot_sysid[2];
        uint32_t withheld[2];
        for (int i = 0; i < 2; i++) cobot_sysid[i] = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        for (int i = 0; i < 2; i++) withheld[i] = (uint32_t)take_u(cur, UINT32_MAX, &ok);
        float max_roll_rate = take_f(cur, &ok);
        if (ok) {
            mavlink_msg_shapeshifter_configuration_pack(sysid, compid, msg, time_usec, configuration, imu, base,
                                                        top, link_ok, stop, rolled, cobot_sysid, withheld,
                                                        max_roll_rate);
        }
    } else if (strcmp(name, "SHAPESHIFTER_ROLL_SETPOINT") == 0) {
        uint8_t ts = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        uint8_t tc = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        uint32_t t_ms = (uint32_t)take_u(cur, UINT32_MAX, &ok);
        float x = take_f(cur, &ok);
        float y = take_f(cur, &ok);
        float z = take_f(cur, &ok);
        if (ok) {
            mavlink_msg_shapeshifter_roll_setpoint_pack(sysid, compid, msg, ts, tc, t_ms, x, y, z);
        }
    } else if (strcmp(name, "SHAPESHIFTER_MOTOR_COMMAND") == 0) {
        uint8_t ts = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        uint8_t tc = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        uint64_t time_usec = take_u(cur, UINT64_MAX, &ok);
        uint32_t seq = (uint32_t)take_u(cur, UINT32_MAX, &ok);
        float speed[4];
        for (int i = 0; i < 4; i++) speed[i] = take_f(cur, &ok);
        uint8_t flags = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        if (ok) {
            mavlink_msg_shapeshifter_motor_command_pack(sysid, compid, msg, ts, tc, time_usec, seq, speed, flags);
        }
    } else if (strcmp(name, "SHAPESHIFTER_ENERGY_STATUS") == 0) {
        uint64_t time_usec = take_u(cur, UINT64_MAX, &ok);
        float p = take_f(cur, &ok);
        float used = take_f(cur, &ok);
        float left = take_f(cur, &ok);
        float roll = take_f(cur, &ok);
        float fly = take_f(cur, &ok);
        if (ok) {
            mavlink_msg_shapeshifter_energy_status_pack(sysid, compid, msg, time_usec, p, used, left, roll, fly);
        }
    } else if (strcmp(name, "SHAPESHIFTER_GROUND_ESTIMATE") == 0) {
        uint64_t time_usec = take_u(cur, UINT64_MAX, &ok);
        float north = take_f(cur, &ok);
        float east = take_f(cur, &ok);
        float crr = take_f(cur, &ok);
        float sigma = take_f(cur, &ok);
        float slope = take_f(cur, &ok);
        float distance = take_f(cur, &ok);
        uint16_t samples = (uint16_t)take_u(cur, UINT16_MAX, &ok);
        if (ok) {
            mavlink_msg_shapeshifter_ground_estimate_pack(sysid, compid, msg, time_usec, north, east, crr, sigma,
                                                          slope, distance, samples);
        }
    } else if (strcmp(name, "COMMAND_LONG") == 0) {
        uint8_t ts = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        uint8_t tc = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        uint16_t command = (uint16_t)take_u(cur, UINT16_MAX, &ok);
        uint8_t confirmation = (uint8_t)take_u(cur, UINT8_MAX, &ok);
        float p[7];
        for (int i = 0; i < 7; i++) p[i] = take_f(cur, &ok);
        if (ok) {
            mavlink_msg_command_long_pack(sysid, compid, msg, ts, tc, command, confirmation, p[0], p[1], p[2],
                                          p[3], p[4], p[5], p[6]);
        }
    } else {
        *why = "unknown message";
        return -1;
    }
    if (!ok) {
        *why = "missing or out-of-range value";
        return -1;
    }
    if (next_token(cur) != NULL) {
        *why = "too many values";
        return -1;
    }
    return 0;
}

/* Prints the decoded message; returns 0 (after an "error" answer) for a message outside the vectors. */
static int print_decoded(const mavlink_message_t *m)
{
    switch (m->msgid) {
    case MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS: {
        mavlink_shapeshifter_dock_status_t d;
        mavlink_msg_shapeshifter_dock_status_decode(m, &d);
        print_header("SHAPESHIFTER_DOCK_STATUS", m);
        printf(" time_usec=%" PRIu64, d.time_usec);
        print_u8_array("pem_state", d.pem_state, 2);
        print_u8_array("contact", d.contact, 2);
        print_f_array("holding_force_n", d.holding_force_n, 2);
        printf(" partner_sysid=%u docked=%u dock_pose=%u", d.partner_sysid, d.docked, d.dock_pose);
        break;
    }
    case MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION: {
        mavlink_shapeshifter_configuration_t d;
        mavlink_msg_shapeshifter_configuration_decode(m, &d);
        print_header("SHAPESHIFTER_CONFIGURATION", m);
        printf(" time_usec=%" PRIu64 " configuration=%u imu_sysid=%u base_sysid=%u top_sysid=%u", d.time_usec,
               d.configuration, d.imu_sysid, d.base_sysid, d.top_sysid);
        printf(" link_ok=%u safety_stop=%u", d.link_ok, d.safety_stop);
        print_f("rolled_distance", d.rolled_distance);
        print_u8_array("cobot_sysid", d.cobot_sysid, 2);
        printf(" frames_withheld=%" PRIu32 ",%" PRIu32, d.frames_withheld[0], d.frames_withheld[1]);
        print_f("max_roll_rate", d.max_roll_rate);
        break;
    }
    case MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT: {
        mavlink_shapeshifter_roll_setpoint_t d;
        mavlink_msg_shapeshifter_roll_setpoint_decode(m, &d);
        print_header("SHAPESHIFTER_ROLL_SETPOINT", m);
        printf(" target_system=%u target_component=%u time_boot_ms=%" PRIu32, d.target_system,
               d.target_component, d.time_boot_ms);
        print_f("body_rate_x", d.body_rate_x);
        print_f("body_rate_y", d.body_rate_y);
        print_f("body_rate_z", d.body_rate_z);
        break;
    }
    case MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND: {
        mavlink_shapeshifter_motor_command_t d;
        mavlink_msg_shapeshifter_motor_command_decode(m, &d);
        print_header("SHAPESHIFTER_MOTOR_COMMAND", m);
        printf(" target_system=%u target_component=%u time_usec=%" PRIu64 " seq=%" PRIu32, d.target_system,
               d.target_component, d.time_usec, d.seq);
        print_f_array("rotor_speed", d.rotor_speed, 4);
        printf(" flags=%u", d.flags);
        break;
    }
    case MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS: {
        mavlink_shapeshifter_energy_status_t d;
        mavlink_msg_shapeshifter_energy_status_decode(m, &d);
        print_header("SHAPESHIFTER_ENERGY_STATUS", m);
        printf(" time_usec=%" PRIu64, d.time_usec);
        print_f("electrical_power", d.electrical_power);
        print_f("energy_used", d.energy_used);
        print_f("energy_remaining", d.energy_remaining);
        print_f("range_roll", d.range_roll);
        print_f("range_fly", d.range_fly);
        break;
    }
    case MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE: {
        mavlink_shapeshifter_ground_estimate_t d;
        mavlink_msg_shapeshifter_ground_estimate_decode(m, &d);
        print_header("SHAPESHIFTER_GROUND_ESTIMATE", m);
        printf(" time_usec=%" PRIu64, d.time_usec);
        print_f("north", d.north);
        print_f("east", d.east);
        print_f("crr", d.crr);
        print_f("crr_sigma", d.crr_sigma);
        print_f("slope", d.slope);
        print_f("distance", d.distance);
        printf(" samples=%u", (unsigned)d.samples);
        break;
    }
    case MAVLINK_MSG_ID_COMMAND_LONG: {
        mavlink_command_long_t d;
        mavlink_msg_command_long_decode(m, &d);
        print_header("COMMAND_LONG", m);
        printf(" target_system=%u target_component=%u command=%u confirmation=%u", d.target_system,
               d.target_component, d.command, d.confirmation);
        print_f("param1", d.param1);
        print_f("param2", d.param2);
        print_f("param3", d.param3);
        print_f("param4", d.param4);
        print_f("param5", d.param5);
        print_f("param6", d.param6);
        print_f("param7", d.param7);
        break;
    }
    default:
        printf("error message id %u is not a vector message\n", (unsigned)m->msgid);
        return 0;
    }
    printf("\n");
    return 1;
}

static int hex_nibble(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* Returns 1 when the request was served, 0 when it got an "error" answer. */
static int serve(char *line)
{
    char *cur = line;
    char *verb = next_token(&cur);
    if (verb == NULL) {
        printf("error empty request\n");
        return 0;
    }
    if (strcmp(verb, "pack") == 0) {
        int ok = 1;
        uint8_t sysid = (uint8_t)take_u(&cur, UINT8_MAX, &ok);
        uint8_t compid = (uint8_t)take_u(&cur, UINT8_MAX, &ok);
        uint8_t seq = (uint8_t)take_u(&cur, UINT8_MAX, &ok);
        char *name = next_token(&cur);
        if (!ok || name == NULL) {
            printf("error pack needs SYSID COMPID SEQ MSGNAME\n");
            return 0;
        }
        mavlink_message_t msg;
        const char *why = "";
        /* The pack functions take the sequence number from channel 0's status. */
        mavlink_get_channel_status(MAVLINK_COMM_0)->current_tx_seq = seq;
        if (pack(name, &cur, sysid, compid, &msg, &why) != 0) {
            printf("error %s: %s\n", name, why);
            return 0;
        }
        uint8_t buf[MAVLINK_MAX_PACKET_LEN];
        uint16_t n = mavlink_msg_to_send_buffer(buf, &msg);
        printf("frame ");
        for (uint16_t i = 0; i < n; i++) {
            printf("%02x", buf[i]);
        }
        printf("\n");
        return 1;
    }
    if (strcmp(verb, "decode") == 0) {
        char *hex = next_token(&cur);
        size_t len = hex ? strlen(hex) : 0;
        if (hex == NULL || len % 2 != 0 || len / 2 > MAVLINK_MAX_PACKET_LEN) {
            printf("error decode needs one frame as an even number of hex digits\n");
            return 0;
        }
        mavlink_message_t msg;
        mavlink_status_t status;
        memset(&status, 0, sizeof status);
        /* A fresh parser state per frame: channel 1 is reset before each request. */
        mavlink_reset_channel_status(MAVLINK_COMM_1);
        int got = 0;
        for (size_t i = 0; i < len; i += 2) {
            int hi = hex_nibble(hex[i]);
            int lo = hex_nibble(hex[i + 1]);
            if (hi < 0 || lo < 0) {
                printf("error bad hex digit at %zu\n", i);
                return 0;
            }
            if (mavlink_parse_char(MAVLINK_COMM_1, (uint8_t)(hi * 16 + lo), &msg, &status)) {
                got = (i + 2 == len);
                if (!got) {
                    printf("error bytes after the end of the frame\n");
                    return 0;
                }
            }
        }
        if (!got) {
            printf("error no valid frame (bad CRC, unknown id or truncated; parse errors %u)\n",
                   (unsigned)status.parse_error);
            return 0;
        }
        return print_decoded(&msg);
    }
    printf("error unknown request %s\n", verb);
    return 0;
}

int main(void)
{
    static char line[MAX_LINE];
    int errors = 0;
    while (fgets(line, sizeof line, stdin) != NULL) {
        if (strchr(line, '\n') == NULL && !feof(stdin)) {
            printf("error line longer than %d characters\n", MAX_LINE - 1);
            errors++;
            int c;
            while ((c = getchar()) != EOF && c != '\n') {
            }
            continue;
        }
        if (!serve(line)) {
            errors++;
        }
        fflush(stdout);
    }
    return errors > 100 ? 100 : errors;
}
