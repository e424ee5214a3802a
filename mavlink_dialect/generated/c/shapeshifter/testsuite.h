/** @file
 *    @brief MAVLink comm protocol testsuite generated from shapeshifter.xml
 *    @see https://mavlink.io/en/
 */
#pragma once
#ifndef SHAPESHIFTER_TESTSUITE_H
#define SHAPESHIFTER_TESTSUITE_H

#ifdef __cplusplus
extern "C" {
#endif

#ifndef MAVLINK_TEST_ALL
#define MAVLINK_TEST_ALL
static void mavlink_test_common(uint8_t, uint8_t, mavlink_message_t *last_msg);
static void mavlink_test_shapeshifter(uint8_t, uint8_t, mavlink_message_t *last_msg);

static void mavlink_test_all(uint8_t system_id, uint8_t component_id, mavlink_message_t *last_msg)
{
    mavlink_test_common(system_id, component_id, last_msg);
    mavlink_test_shapeshifter(system_id, component_id, last_msg);
}
#endif

#include "../common/testsuite.h"


static void mavlink_test_shapeshifter_dock_status(uint8_t system_id, uint8_t component_id, mavlink_message_t *last_msg)
{
#ifdef MAVLINK_STATUS_FLAG_OUT_MAVLINK1
    mavlink_status_t *status = mavlink_get_channel_status(MAVLINK_COMM_0);
        if ((status->flags & MAVLINK_STATUS_FLAG_OUT_MAVLINK1) && MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS >= 256) {
            return;
        }
#endif
    mavlink_message_t msg;
        uint8_t buffer[MAVLINK_MAX_PACKET_LEN];
        uint16_t i;
    mavlink_shapeshifter_dock_status_t packet_in = {
        93372036854775807ULL,{ 73.0, 74.0 },{ 53, 54 },{ 187, 188 },65,132,199
    };
    mavlink_shapeshifter_dock_status_t packet1, packet2;
        memset(&packet1, 0, sizeof(packet1));
        packet1.time_usec = packet_in.time_usec;
        packet1.partner_sysid = packet_in.partner_sysid;
        packet1.docked = packet_in.docked;
        packet1.dock_pose = packet_in.dock_pose;
        
        mav_array_memcpy(packet1.holding_force_n, packet_in.holding_force_n, sizeof(float)*2);
        mav_array_memcpy(packet1.pem_state, packet_in.pem_state, sizeof(uint8_t)*2);
        mav_array_memcpy(packet1.contact, packet_in.contact, sizeof(uint8_t)*2);
        
#ifdef MAVLINK_STATUS_FLAG_OUT_MAVLINK1
        if (status->flags & MAVLINK_STATUS_FLAG_OUT_MAVLINK1) {
           // cope with extensions
           memset(MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_MIN_LEN + (char *)&packet1, 0, sizeof(packet1)-MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_MIN_LEN);
        }
#endif
        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_dock_status_encode(system_id, component_id, &msg, &packet1);
    mavlink_msg_shapeshifter_dock_status_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_dock_status_pack(system_id, component_id, &msg , packet1.time_usec , packet1.pem_state , packet1.contact , packet1.holding_force_n , packet1.partner_sysid , packet1.docked , packet1.dock_pose );
    mavlink_msg_shapeshifter_dock_status_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_dock_status_pack_chan(system_id, component_id, MAVLINK_COMM_0, &msg , packet1.time_usec , packet1.pem_state , packet1.contact , packet1.holding_force_n , packet1.partner_sysid , packet1.docked , packet1.dock_pose );
    mavlink_msg_shapeshifter_dock_status_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
        mavlink_msg_to_send_buffer(buffer, &msg);
        for (i=0; i<mavlink_msg_get_send_buffer_length(&msg); i++) {
            comm_send_ch(MAVLINK_COMM_0, buffer[i]);
        }
    mavlink_msg_shapeshifter_dock_status_decode(last_msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);
        
        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_dock_status_send(MAVLINK_COMM_1 , packet1.time_usec , packet1.pem_state , packet1.contact , packet1.holding_force_n , packet1.partner_sysid , packet1.docked , packet1.dock_pose );
    mavlink_msg_shapeshifter_dock_status_decode(last_msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

#ifdef MAVLINK_HAVE_GET_MESSAGE_INFO
    MAVLINK_ASSERT(mavlink_get_message_info_by_name("SHAPESHIFTER_DOCK_STATUS") != NULL);
    MAVLINK_ASSERT(mavlink_get_message_info_by_id(MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS) != NULL);
#endif
}

static void mavlink_test_shapeshifter_configuration(uint8_t system_id, uint8_t component_id, mavlink_message_t *last_msg)
{
#ifdef MAVLINK_STATUS_FLAG_OUT_MAVLINK1
    mavlink_status_t *status = mavlink_get_channel_status(MAVLINK_COMM_0);
        if ((status->flags & MAVLINK_STATUS_FLAG_OUT_MAVLINK1) && MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION >= 256) {
            return;
        }
#endif
    mavlink_message_t msg;
        uint8_t buffer[MAVLINK_MAX_PACKET_LEN];
        uint16_t i;
    mavlink_shapeshifter_configuration_t packet_in = {
        93372036854775807ULL,73.0,41,108,175,242,53,120,{ 187, 188 },{ 963498504, 963498505 },213.0
    };
    mavlink_shapeshifter_configuration_t packet1, packet2;
        memset(&packet1, 0, sizeof(packet1));
        packet1.time_usec = packet_in.time_usec;
        packet1.rolled_distance = packet_in.rolled_distance;
        packet1.configuration = packet_in.configuration;
        packet1.imu_sysid = packet_in.imu_sysid;
        packet1.base_sysid = packet_in.base_sysid;
        packet1.top_sysid = packet_in.top_sysid;
        packet1.link_ok = packet_in.link_ok;
        packet1.safety_stop = packet_in.safety_stop;
        packet1.max_roll_rate = packet_in.max_roll_rate;
        
        mav_array_memcpy(packet1.cobot_sysid, packet_in.cobot_sysid, sizeof(uint8_t)*2);
        mav_array_memcpy(packet1.frames_withheld, packet_in.frames_withheld, sizeof(uint32_t)*2);
        
#ifdef MAVLINK_STATUS_FLAG_OUT_MAVLINK1
        if (status->flags & MAVLINK_STATUS_FLAG_OUT_MAVLINK1) {
           // cope with extensions
           memset(MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_MIN_LEN + (char *)&packet1, 0, sizeof(packet1)-MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_MIN_LEN);
        }
#endif
        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_configuration_encode(system_id, component_id, &msg, &packet1);
    mavlink_msg_shapeshifter_configuration_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_configuration_pack(system_id, component_id, &msg , packet1.time_usec , packet1.configuration , packet1.imu_sysid , packet1.base_sysid , packet1.top_sysid , packet1.link_ok , packet1.safety_stop , packet1.rolled_distance , packet1.cobot_sysid , packet1.frames_withheld , packet1.max_roll_rate );
    mavlink_msg_shapeshifter_configuration_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_configuration_pack_chan(system_id, component_id, MAVLINK_COMM_0, &msg , packet1.time_usec , packet1.configuration , packet1.imu_sysid , packet1.base_sysid , packet1.top_sysid , packet1.link_ok , packet1.safety_stop , packet1.rolled_distance , packet1.cobot_sysid , packet1.frames_withheld , packet1.max_roll_rate );
    mavlink_msg_shapeshifter_configuration_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
        mavlink_msg_to_send_buffer(buffer, &msg);
        for (i=0; i<mavlink_msg_get_send_buffer_length(&msg); i++) {
            comm_send_ch(MAVLINK_COMM_0, buffer[i]);
        }
    mavlink_msg_shapeshifter_configuration_decode(last_msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);
        
        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_configuration_send(MAVLINK_COMM_1 , packet1.time_usec , packet1.configuration , packet1.imu_sysid , packet1.base_sysid , packet1.top_sysid , packet1.link_ok , packet1.safety_stop , packet1.rolled_distance , packet1.cobot_sysid , packet1.frames_withheld , packet1.max_roll_rate );
    mavlink_msg_shapeshifter_configuration_decode(last_msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

#ifdef MAVLINK_HAVE_GET_MESSAGE_INFO
    MAVLINK_ASSERT(mavlink_get_message_info_by_name("SHAPESHIFTER_CONFIGURATION") != NULL);
    MAVLINK_ASSERT(mavlink_get_message_info_by_id(MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION) != NULL);
#endif
}

static void mavlink_test_shapeshifter_roll_setpoint(uint8_t system_id, uint8_t component_id, mavlink_message_t *last_msg)
{
#ifdef MAVLINK_STATUS_FLAG_OUT_MAVLINK1
    mavlink_status_t *status = mavlink_get_channel_status(MAVLINK_COMM_0);
        if ((status->flags & MAVLINK_STATUS_FLAG_OUT_MAVLINK1) && MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT >= 256) {
            return;
        }
#endif
    mavlink_message_t msg;
        uint8_t buffer[MAVLINK_MAX_PACKET_LEN];
        uint16_t i;
    mavlink_shapeshifter_roll_setpoint_t packet_in = {
        963497464,45.0,73.0,101.0,53,120
    };
    mavlink_shapeshifter_roll_setpoint_t packet1, packet2;
        memset(&packet1, 0, sizeof(packet1));
        packet1.time_boot_ms = packet_in.time_boot_ms;
        packet1.body_rate_x = packet_in.body_rate_x;
        packet1.body_rate_y = packet_in.body_rate_y;
        packet1.body_rate_z = packet_in.body_rate_z;
        packet1.target_system = packet_in.target_system;
        packet1.target_component = packet_in.target_component;
        
        
#ifdef MAVLINK_STATUS_FLAG_OUT_MAVLINK1
        if (status->flags & MAVLINK_STATUS_FLAG_OUT_MAVLINK1) {
           // cope with extensions
           memset(MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_MIN_LEN + (char *)&packet1, 0, sizeof(packet1)-MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_MIN_LEN);
        }
#endif
        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_roll_setpoint_encode(system_id, component_id, &msg, &packet1);
    mavlink_msg_shapeshifter_roll_setpoint_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_roll_setpoint_pack(system_id, component_id, &msg , packet1.target_system , packet1.target_component , packet1.time_boot_ms , packet1.body_rate_x , packet1.body_rate_y , packet1.body_rate_z );
    mavlink_msg_shapeshifter_roll_setpoint_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_roll_setpoint_pack_chan(system_id, component_id, MAVLINK_COMM_0, &msg , packet1.target_system , packet1.target_component , packet1.time_boot_ms , packet1.body_rate_x , packet1.body_rate_y , packet1.body_rate_z );
    mavlink_msg_shapeshifter_roll_setpoint_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
        mavlink_msg_to_send_buffer(buffer, &msg);
        for (i=0; i<mavlink_msg_get_send_buffer_length(&msg); i++) {
            comm_send_ch(MAVLINK_COMM_0, buffer[i]);
        }
    mavlink_msg_shapeshifter_roll_setpoint_decode(last_msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);
        
        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_roll_setpoint_send(MAVLINK_COMM_1 , packet1.target_system , packet1.target_component , packet1.time_boot_ms , packet1.body_rate_x , packet1.body_rate_y , packet1.body_rate_z );
    mavlink_msg_shapeshifter_roll_setpoint_decode(last_msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

#ifdef MAVLINK_HAVE_GET_MESSAGE_INFO
    MAVLINK_ASSERT(mavlink_get_message_info_by_name("SHAPESHIFTER_ROLL_SETPOINT") != NULL);
    MAVLINK_ASSERT(mavlink_get_message_info_by_id(MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT) != NULL);
#endif
}

static void mavlink_test_shapeshifter_motor_command(uint8_t system_id, uint8_t component_id, mavlink_message_t *last_msg)
{
#ifdef MAVLINK_STATUS_FLAG_OUT_MAVLINK1
    mavlink_status_t *status = mavlink_get_channel_status(MAVLINK_COMM_0);
        if ((status->flags & MAVLINK_STATUS_FLAG_OUT_MAVLINK1) && MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND >= 256) {
            return;
        }
#endif
    mavlink_message_t msg;
        uint8_t buffer[MAVLINK_MAX_PACKET_LEN];
        uint16_t i;
    mavlink_shapeshifter_motor_command_t packet_in = {
        93372036854775807ULL,963497880,{ 101.0, 102.0, 103.0, 104.0 },89,156,223
    };
    mavlink_shapeshifter_motor_command_t packet1, packet2;
        memset(&packet1, 0, sizeof(packet1));
        packet1.time_usec = packet_in.time_usec;
        packet1.seq = packet_in.seq;
        packet1.target_system = packet_in.target_system;
        packet1.target_component = packet_in.target_component;
        packet1.flags = packet_in.flags;
        
        mav_array_memcpy(packet1.rotor_speed, packet_in.rotor_speed, sizeof(float)*4);
        
#ifdef MAVLINK_STATUS_FLAG_OUT_MAVLINK1
        if (status->flags & MAVLINK_STATUS_FLAG_OUT_MAVLINK1) {
           // cope with extensions
           memset(MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_MIN_LEN + (char *)&packet1, 0, sizeof(packet1)-MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_MIN_LEN);
        }
#endif
        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_motor_command_encode(system_id, component_id, &msg, &packet1);
    mavlink_msg_shapeshifter_motor_command_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_motor_command_pack(system_id, component_id, &msg , packet1.target_system , packet1.target_component , packet1.time_usec , packet1.seq , packet1.rotor_speed , packet1.flags );
    mavlink_msg_shapeshifter_motor_command_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_motor_command_pack_chan(system_id, component_id, MAVLINK_COMM_0, &msg , packet1.target_system , packet1.target_component , packet1.time_usec , packet1.seq , packet1.rotor_speed , packet1.flags );
    mavlink_msg_shapeshifter_motor_command_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
        mavlink_msg_to_send_buffer(buffer, &msg);
        for (i=0; i<mavlink_msg_get_send_buffer_length(&msg); i++) {
            comm_send_ch(MAVLINK_COMM_0, buffer[i]);
        }
    mavlink_msg_shapeshifter_motor_command_decode(last_msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);
        
        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_motor_command_send(MAVLINK_COMM_1 , packet1.target_system , packet1.target_component , packet1.time_usec , packet1.seq , packet1.rotor_speed , packet1.flags );
    mavlink_msg_shapeshifter_motor_command_decode(last_msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

#ifdef MAVLINK_HAVE_GET_MESSAGE_INFO
    MAVLINK_ASSERT(mavlink_get_message_info_by_name("SHAPESHIFTER_MOTOR_COMMAND") != NULL);
    MAVLINK_ASSERT(mavlink_get_message_info_by_id(MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND) != NULL);
#endif
}

static void mavlink_test_shapeshifter_energy_status(uint8_t system_id, uint8_t component_id, mavlink_message_t *last_msg)
{
#ifdef MAVLINK_STATUS_FLAG_OUT_MAVLINK1
    mavlink_status_t *status = mavlink_get_channel_status(MAVLINK_COMM_0);
        if ((status->flags & MAVLINK_STATUS_FLAG_OUT_MAVLINK1) && MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS >= 256) {
            return;
        }
#endif
    mavlink_message_t msg;
        uint8_t buffer[MAVLINK_MAX_PACKET_LEN];
        uint16_t i;
    mavlink_shapeshifter_energy_status_t packet_in = {
        93372036854775807ULL,73.0,101.0,129.0,157.0,185.0
    };
    mavlink_shapeshifter_energy_status_t packet1, packet2;
        memset(&packet1, 0, sizeof(packet1));
        packet1.time_usec = packet_in.time_usec;
        packet1.electrical_power = packet_in.electrical_power;
        packet1.energy_used = packet_in.energy_used;
        packet1.energy_remaining = packet_in.energy_remaining;
        packet1.range_roll = packet_in.range_roll;
        packet1.range_fly = packet_in.range_fly;
        
        
#ifdef MAVLINK_STATUS_FLAG_OUT_MAVLINK1
        if (status->flags & MAVLINK_STATUS_FLAG_OUT_MAVLINK1) {
           // cope with extensions
           memset(MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_MIN_LEN + (char *)&packet1, 0, sizeof(packet1)-MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_MIN_LEN);
        }
#endif
        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_energy_status_encode(system_id, component_id, &msg, &packet1);
    mavlink_msg_shapeshifter_energy_status_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_energy_status_pack(system_id, component_id, &msg , packet1.time_usec , packet1.electrical_power , packet1.energy_used , packet1.energy_remaining , packet1.range_roll , packet1.range_fly );
    mavlink_msg_shapeshifter_energy_status_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_energy_status_pack_chan(system_id, component_id, MAVLINK_COMM_0, &msg , packet1.time_usec , packet1.electrical_power , packet1.energy_used , packet1.energy_remaining , packet1.range_roll , packet1.range_fly );
    mavlink_msg_shapeshifter_energy_status_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
        mavlink_msg_to_send_buffer(buffer, &msg);
        for (i=0; i<mavlink_msg_get_send_buffer_length(&msg); i++) {
            comm_send_ch(MAVLINK_COMM_0, buffer[i]);
        }
    mavlink_msg_shapeshifter_energy_status_decode(last_msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);
        
        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_energy_status_send(MAVLINK_COMM_1 , packet1.time_usec , packet1.electrical_power , packet1.energy_used , packet1.energy_remaining , packet1.range_roll , packet1.range_fly );
    mavlink_msg_shapeshifter_energy_status_decode(last_msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

#ifdef MAVLINK_HAVE_GET_MESSAGE_INFO
    MAVLINK_ASSERT(mavlink_get_message_info_by_name("SHAPESHIFTER_ENERGY_STATUS") != NULL);
    MAVLINK_ASSERT(mavlink_get_message_info_by_id(MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS) != NULL);
#endif
}

static void mavlink_test_shapeshifter_ground_estimate(uint8_t system_id, uint8_t component_id, mavlink_message_t *last_msg)
{
#ifdef MAVLINK_STATUS_FLAG_OUT_MAVLINK1
    mavlink_status_t *status = mavlink_get_channel_status(MAVLINK_COMM_0);
        if ((status->flags & MAVLINK_STATUS_FLAG_OUT_MAVLINK1) && MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE >= 256) {
            return;
        }
#endif
    mavlink_message_t msg;
        uint8_t buffer[MAVLINK_MAX_PACKET_LEN];
        uint16_t i;
    mavlink_shapeshifter_ground_estimate_t packet_in = {
        93372036854775807ULL,73.0,101.0,129.0,157.0,185.0,213.0,18899
    };
    mavlink_shapeshifter_ground_estimate_t packet1, packet2;
        memset(&packet1, 0, sizeof(packet1));
        packet1.time_usec = packet_in.time_usec;
        packet1.north = packet_in.north;
        packet1.east = packet_in.east;
        packet1.crr = packet_in.crr;
        packet1.crr_sigma = packet_in.crr_sigma;
        packet1.slope = packet_in.slope;
        packet1.distance = packet_in.distance;
        packet1.samples = packet_in.samples;
        
        
#ifdef MAVLINK_STATUS_FLAG_OUT_MAVLINK1
        if (status->flags & MAVLINK_STATUS_FLAG_OUT_MAVLINK1) {
           // cope with extensions
           memset(MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_MIN_LEN + (char *)&packet1, 0, sizeof(packet1)-MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_MIN_LEN);
        }
#endif
        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_ground_estimate_encode(system_id, component_id, &msg, &packet1);
    mavlink_msg_shapeshifter_ground_estimate_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_ground_estimate_pack(system_id, component_id, &msg , packet1.time_usec , packet1.north , packet1.east , packet1.crr , packet1.crr_sigma , packet1.slope , packet1.distance , packet1.samples );
    mavlink_msg_shapeshifter_ground_estimate_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_ground_estimate_pack_chan(system_id, component_id, MAVLINK_COMM_0, &msg , packet1.time_usec , packet1.north , packet1.east , packet1.crr , packet1.crr_sigma , packet1.slope , packet1.distance , packet1.samples );
    mavlink_msg_shapeshifter_ground_estimate_decode(&msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

        memset(&packet2, 0, sizeof(packet2));
        mavlink_msg_to_send_buffer(buffer, &msg);
        for (i=0; i<mavlink_msg_get_send_buffer_length(&msg); i++) {
            comm_send_ch(MAVLINK_COMM_0, buffer[i]);
        }
    mavlink_msg_shapeshifter_ground_estimate_decode(last_msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);
        
        memset(&packet2, 0, sizeof(packet2));
    mavlink_msg_shapeshifter_ground_estimate_send(MAVLINK_COMM_1 , packet1.time_usec , packet1.north , packet1.east , packet1.crr , packet1.crr_sigma , packet1.slope , packet1.distance , packet1.samples );
    mavlink_msg_shapeshifter_ground_estimate_decode(last_msg, &packet2);
        MAVLINK_ASSERT(memcmp(&packet1, &packet2, sizeof(packet1)) == 0);

#ifdef MAVLINK_HAVE_GET_MESSAGE_INFO
    MAVLINK_ASSERT(mavlink_get_message_info_by_name("SHAPESHIFTER_GROUND_ESTIMATE") != NULL);
    MAVLINK_ASSERT(mavlink_get_message_info_by_id(MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE) != NULL);
#endif
}

static void mavlink_test_shapeshifter(uint8_t system_id, uint8_t component_id, mavlink_message_t *last_msg)
{
    mavlink_test_shapeshifter_dock_status(system_id, component_id, last_msg);
    mavlink_test_shapeshifter_configuration(system_id, component_id, last_msg);
    mavlink_test_shapeshifter_roll_setpoint(system_id, component_id, last_msg);
    mavlink_test_shapeshifter_motor_command(system_id, component_id, last_msg);
    mavlink_test_shapeshifter_energy_status(system_id, component_id, last_msg);
    mavlink_test_shapeshifter_ground_estimate(system_id, component_id, last_msg);
}

#ifdef __cplusplus
}
#endif // __cplusplus
#endif // SHAPESHIFTER_TESTSUITE_H
