#pragma once
// MESSAGE SHAPESHIFTER_CONFIGURATION PACKING

#include <stdint.h>

#define MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION 54101


typedef struct __mavlink_shapeshifter_configuration_t {
 uint64_t time_usec; /*< [us] Timestamp (vehicle time of the leading Cobot).*/
 float rolled_distance; /*< [m] Distance rolled since the pair docked.*/
 uint8_t configuration; /*<  Current configuration.*/
 uint8_t imu_sysid; /*<  System id whose IMU leads the rolling controller.*/
 uint8_t base_sysid; /*<  System id of the base Cobot (0 if not chosen).*/
 uint8_t top_sysid; /*<  System id of the top Cobot (0 if not chosen).*/
 uint8_t link_ok; /*<  Bit i set when the link to Cobot i (0-based) is healthy.*/
 uint8_t safety_stop; /*<  1 while the rolling controller holds zero torque after a fault.*/
 uint8_t cobot_sysid[2]; /*<  System id of the Cobot on link i (0-based), 0 if none.*/
 uint32_t frames_withheld[2]; /*<  Frames from the autopilot on link i that the companion did not forward to the GCS since it started (answered in its place, as TIMESYNC, or addressed to the companion): a GCS that counts sequence gaps as lost packets subtracts them.*/
 float max_roll_rate; /*< [rad/s] The largest body rate the companion accepts for the rolling pair (ROLL_SETPOINT and ROLL_DISTANCE); 0 if not reported. A GCS refuses larger rates before sending them.*/
} mavlink_shapeshifter_configuration_t;

#define MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN 32
#define MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_MIN_LEN 18
#define MAVLINK_MSG_ID_54101_LEN 32
#define MAVLINK_MSG_ID_54101_MIN_LEN 18

#define MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_CRC 156
#define MAVLINK_MSG_ID_54101_CRC 156

#define MAVLINK_MSG_SHAPESHIFTER_CONFIGURATION_FIELD_COBOT_SYSID_LEN 2
#define MAVLINK_MSG_SHAPESHIFTER_CONFIGURATION_FIELD_FRAMES_WITHHELD_LEN 2

#if MAVLINK_COMMAND_24BIT
#define MAVLINK_MESSAGE_INFO_SHAPESHIFTER_CONFIGURATION { \
    54101, \
    "SHAPESHIFTER_CONFIGURATION", \
    11, \
    {  { "time_usec", NULL, MAVLINK_TYPE_UINT64_T, 0, 0, offsetof(mavlink_shapeshifter_configuration_t, time_usec) }, \
         { "configuration", NULL, MAVLINK_TYPE_UINT8_T, 0, 12, offsetof(mavlink_shapeshifter_configuration_t, configuration) }, \
         { "imu_sysid", NULL, MAVLINK_TYPE_UINT8_T, 0, 13, offsetof(mavlink_shapeshifter_configuration_t, imu_sysid) }, \
         { "base_sysid", NULL, MAVLINK_TYPE_UINT8_T, 0, 14, offsetof(mavlink_shapeshifter_configuration_t, base_sysid) }, \
         { "top_sysid", NULL, MAVLINK_TYPE_UINT8_T, 0, 15, offsetof(mavlink_shapeshifter_configuration_t, top_sysid) }, \
         { "link_ok", NULL, MAVLINK_TYPE_UINT8_T, 0, 16, offsetof(mavlink_shapeshifter_configuration_t, link_ok) }, \
         { "safety_stop", NULL, MAVLINK_TYPE_UINT8_T, 0, 17, offsetof(mavlink_shapeshifter_configuration_t, safety_stop) }, \
         { "rolled_distance", NULL, MAVLINK_TYPE_FLOAT, 0, 8, offsetof(mavlink_shapeshifter_configuration_t, rolled_distance) }, \
         { "cobot_sysid", NULL, MAVLINK_TYPE_UINT8_T, 2, 18, offsetof(mavlink_shapeshifter_configuration_t, cobot_sysid) }, \
         { "frames_withheld", NULL, MAVLINK_TYPE_UINT32_T, 2, 20, offsetof(mavlink_shapeshifter_configuration_t, frames_withheld) }, \
         { "max_roll_rate", NULL, MAVLINK_TYPE_FLOAT, 0, 28, offsetof(mavlink_shapeshifter_configuration_t, max_roll_rate) }, \
         } \
}
#else
#define MAVLINK_MESSAGE_INFO_SHAPESHIFTER_CONFIGURATION { \
    "SHAPESHIFTER_CONFIGURATION", \
    11, \
    {  { "time_usec", NULL, MAVLINK_TYPE_UINT64_T, 0, 0, offsetof(mavlink_shapeshifter_configuration_t, time_usec) }, \
         { "configuration", NULL, MAVLINK_TYPE_UINT8_T, 0, 12, offsetof(mavlink_shapeshifter_configuration_t, configuration) }, \
         { "imu_sysid", NULL, MAVLINK_TYPE_UINT8_T, 0, 13, offsetof(mavlink_shapeshifter_configuration_t, imu_sysid) }, \
         { "base_sysid", NULL, MAVLINK_TYPE_UINT8_T, 0, 14, offsetof(mavlink_shapeshifter_configuration_t, base_sysid) }, \
         { "top_sysid", NULL, MAVLINK_TYPE_UINT8_T, 0, 15, offsetof(mavlink_shapeshifter_configuration_t, top_sysid) }, \
         { "link_ok", NULL, MAVLINK_TYPE_UINT8_T, 0, 16, offsetof(mavlink_shapeshifter_configuration_t, link_ok) }, \
         { "safety_stop", NULL, MAVLINK_TYPE_UINT8_T, 0, 17, offsetof(mavlink_shapeshifter_configuration_t, safety_stop) }, \
         { "rolled_distance", NULL, MAVLINK_TYPE_FLOAT, 0, 8, offsetof(mavlink_shapeshifter_configuration_t, rolled_distance) }, \
         { "cobot_sysid", NULL, MAVLINK_TYPE_UINT8_T, 2, 18, offsetof(mavlink_shapeshifter_configuration_t, cobot_sysid) }, \
         { "frames_withheld", NULL, MAVLINK_TYPE_UINT32_T, 2, 20, offsetof(mavlink_shapeshifter_configuration_t, frames_withheld) }, \
         { "max_roll_rate", NULL, MAVLINK_TYPE_FLOAT, 0, 28, offsetof(mavlink_shapeshifter_configuration_t, max_roll_rate) }, \
         } \
}
#endif

/**
 * @brief Pack a shapeshifter_configuration message
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param msg The MAVLink message to compress the data into
 *
 * @param time_usec [us] Timestamp (vehicle time of the leading Cobot).
 * @param configuration  Current configuration.
 * @param imu_sysid  System id whose IMU leads the rolling controller.
 * @param base_sysid  System id of the base Cobot (0 if not chosen).
 * @param top_sysid  System id of the top Cobot (0 if not chosen).
 * @param link_ok  Bit i set when the link to Cobot i (0-based) is healthy.
 * @param safety_stop  1 while the rolling controller holds zero torque after a fault.
 * @param rolled_distance [m] Distance rolled since the pair docked.
 * @param cobot_sysid  System id of the Cobot on link i (0-based), 0 if none.
 * @param frames_withheld  Frames from the autopilot on link i that the companion did not forward to the GCS since it started (answered in its place, as TIMESYNC, or addressed to the companion): a GCS that counts sequence gaps as lost packets subtracts them.
 * @param max_roll_rate [rad/s] The largest body rate the companion accepts for the rolling pair (ROLL_SETPOINT and ROLL_DISTANCE); 0 if not reported. A GCS refuses larger rates before sending them.
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_configuration_pack(uint8_t system_id, uint8_t component_id, mavlink_message_t* msg,
                               uint64_t time_usec, uint8_t configuration, uint8_t imu_sysid, uint8_t base_sysid, uint8_t top_sysid, uint8_t link_ok, uint8_t safety_stop, float rolled_distance, const uint8_t *cobot_sysid, const uint32_t *frames_withheld, float max_roll_rate)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_float(buf, 8, rolled_distance);
    _mav_put_uint8_t(buf, 12, configuration);
    _mav_put_uint8_t(buf, 13, imu_sysid);
    _mav_put_uint8_t(buf, 14, base_sysid);
    _mav_put_uint8_t(buf, 15, top_sysid);
    _mav_put_uint8_t(buf, 16, link_ok);
    _mav_put_uint8_t(buf, 17, safety_stop);
    _mav_put_float(buf, 28, max_roll_rate);
    _mav_put_uint8_t_array(buf, 18, cobot_sysid, 2);
    _mav_put_uint32_t_array(buf, 20, frames_withheld, 2);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN);
#else
    mavlink_shapeshifter_configuration_t packet;
    packet.time_usec = time_usec;
    packet.rolled_distance = rolled_distance;
    packet.configuration = configuration;
    packet.imu_sysid = imu_sysid;
    packet.base_sysid = base_sysid;
    packet.top_sysid = top_sysid;
    packet.link_ok = link_ok;
    packet.safety_stop = safety_stop;
    packet.max_roll_rate = max_roll_rate;
    mav_array_memcpy(packet.cobot_sysid, cobot_sysid, sizeof(uint8_t)*2);
    mav_array_memcpy(packet.frames_withheld, frames_withheld, sizeof(uint32_t)*2);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION;
    return mavlink_finalize_message(msg, system_id, component_id, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_CRC);
}

/**
 * @brief Pack a shapeshifter_configuration message
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param status MAVLink status structure
 * @param msg The MAVLink message to compress the data into
 *
 * @param time_usec [us] Timestamp (vehicle time of the leading Cobot).
 * @param configuration  Current configuration.
 * @param imu_sysid  System id whose IMU leads the rolling controller.
 * @param base_sysid  System id of the base Cobot (0 if not chosen).
 * @param top_sysid  System id of the top Cobot (0 if not chosen).
 * @param link_ok  Bit i set when the link to Cobot i (0-based) is healthy.
 * @param safety_stop  1 while the rolling controller holds zero torque after a fault.
 * @param rolled_distance [m] Distance rolled since the pair docked.
 * @param cobot_sysid  System id of the Cobot on link i (0-based), 0 if none.
 * @param frames_withheld  Frames from the autopilot on link i that the companion did not forward to the GCS since it started (answered in its place, as TIMESYNC, or addressed to the companion): a GCS that counts sequence gaps as lost packets subtracts them.
 * @param max_roll_rate [rad/s] The largest body rate the companion accepts for the rolling pair (ROLL_SETPOINT and ROLL_DISTANCE); 0 if not reported. A GCS refuses larger rates before sending them.
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_configuration_pack_status(uint8_t system_id, uint8_t component_id, mavlink_status_t *_status, mavlink_message_t* msg,
                               uint64_t time_usec, uint8_t configuration, uint8_t imu_sysid, uint8_t base_sysid, uint8_t top_sysid, uint8_t link_ok, uint8_t safety_stop, float rolled_distance, const uint8_t *cobot_sysid, const uint32_t *frames_withheld, float max_roll_rate)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_float(buf, 8, rolled_distance);
    _mav_put_uint8_t(buf, 12, configuration);
    _mav_put_uint8_t(buf, 13, imu_sysid);
    _mav_put_uint8_t(buf, 14, base_sysid);
    _mav_put_uint8_t(buf, 15, top_sysid);
    _mav_put_uint8_t(buf, 16, link_ok);
    _mav_put_uint8_t(buf, 17, safety_stop);
    _mav_put_float(buf, 28, max_roll_rate);
    _mav_put_uint8_t_array(buf, 18, cobot_sysid, 2);
    _mav_put_uint32_t_array(buf, 20, frames_withheld, 2);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN);
#else
    mavlink_shapeshifter_configuration_t packet;
    packet.time_usec = time_usec;
    packet.rolled_distance = rolled_distance;
    packet.configuration = configuration;
    packet.imu_sysid = imu_sysid;
    packet.base_sysid = base_sysid;
    packet.top_sysid = top_sysid;
    packet.link_ok = link_ok;
    packet.safety_stop = safety_stop;
    packet.max_roll_rate = max_roll_rate;
    mav_array_memcpy(packet.cobot_sysid, cobot_sysid, sizeof(uint8_t)*2);
    mav_array_memcpy(packet.frames_withheld, frames_withheld, sizeof(uint32_t)*2);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION;
#if MAVLINK_CRC_EXTRA
    return mavlink_finalize_message_buffer(msg, system_id, component_id, _status, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_CRC);
#else
    return mavlink_finalize_message_buffer(msg, system_id, component_id, _status, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN);
#endif
}

/**
 * @brief Pack a shapeshifter_configuration message on a channel
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param chan The MAVLink channel this message will be sent over
 * @param msg The MAVLink message to compress the data into
 * @param time_usec [us] Timestamp (vehicle time of the leading Cobot).
 * @param configuration  Current configuration.
 * @param imu_sysid  System id whose IMU leads the rolling controller.
 * @param base_sysid  System id of the base Cobot (0 if not chosen).
 * @param top_sysid  System id of the top Cobot (0 if not chosen).
 * @param link_ok  Bit i set when the link to Cobot i (0-based) is healthy.
 * @param safety_stop  1 while the rolling controller holds zero torque after a fault.
 * @param rolled_distance [m] Distance rolled since the pair docked.
 * @param cobot_sysid  System id of the Cobot on link i (0-based), 0 if none.
 * @param frames_withheld  Frames from the autopilot on link i that the companion did not forward to the GCS since it started (answered in its place, as TIMESYNC, or addressed to the companion): a GCS that counts sequence gaps as lost packets subtracts them.
 * @param max_roll_rate [rad/s] The largest body rate the companion accepts for the rolling pair (ROLL_SETPOINT and ROLL_DISTANCE); 0 if not reported. A GCS refuses larger rates before sending them.
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_configuration_pack_chan(uint8_t system_id, uint8_t component_id, uint8_t chan,
                               mavlink_message_t* msg,
                                   uint64_t time_usec,uint8_t configuration,uint8_t imu_sysid,uint8_t base_sysid,uint8_t top_sysid,uint8_t link_ok,uint8_t safety_stop,float rolled_distance,const uint8_t *cobot_sysid,const uint32_t *frames_withheld,float max_roll_rate)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_float(buf, 8, rolled_distance);
    _mav_put_uint8_t(buf, 12, configuration);
    _mav_put_uint8_t(buf, 13, imu_sysid);
    _mav_put_uint8_t(buf, 14, base_sysid);
    _mav_put_uint8_t(buf, 15, top_sysid);
    _mav_put_uint8_t(buf, 16, link_ok);
    _mav_put_uint8_t(buf, 17, safety_stop);
    _mav_put_float(buf, 28, max_roll_rate);
    _mav_put_uint8_t_array(buf, 18, cobot_sysid, 2);
    _mav_put_uint32_t_array(buf, 20, frames_withheld, 2);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN);
#else
    mavlink_shapeshifter_configuration_t packet;
    packet.time_usec = time_usec;
    packet.rolled_distance = rolled_distance;
    packet.configuration = configuration;
    packet.imu_sysid = imu_sysid;
    packet.base_sysid = base_sysid;
    packet.top_sysid = top_sysid;
    packet.link_ok = link_ok;
    packet.safety_stop = safety_stop;
    packet.max_roll_rate = max_roll_rate;
    mav_array_memcpy(packet.cobot_sysid, cobot_sysid, sizeof(uint8_t)*2);
    mav_array_memcpy(packet.frames_withheld, frames_withheld, sizeof(uint32_t)*2);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION;
    return mavlink_finalize_message_chan(msg, system_id, component_id, chan, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_CRC);
}

/**
 * @brief Encode a shapeshifter_configuration struct
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_configuration C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_configuration_encode(uint8_t system_id, uint8_t component_id, mavlink_message_t* msg, const mavlink_shapeshifter_configuration_t* shapeshifter_configuration)
{
    return mavlink_msg_shapeshifter_configuration_pack(system_id, component_id, msg, shapeshifter_configuration->time_usec, shapeshifter_configuration->configuration, shapeshifter_configuration->imu_sysid, shapeshifter_configuration->base_sysid, shapeshifter_configuration->top_sysid, shapeshifter_configuration->link_ok, shapeshifter_configuration->safety_stop, shapeshifter_configuration->rolled_distance, shapeshifter_configuration->cobot_sysid, shapeshifter_configuration->frames_withheld, shapeshifter_configuration->max_roll_rate);
}

/**
 * @brief Encode a shapeshifter_configuration struct on a channel
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param chan The MAVLink channel this message will be sent over
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_configuration C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_configuration_encode_chan(uint8_t system_id, uint8_t component_id, uint8_t chan, mavlink_message_t* msg, const mavlink_shapeshifter_configuration_t* shapeshifter_configuration)
{
    return mavlink_msg_shapeshifter_configuration_pack_chan(system_id, component_id, chan, msg, shapeshifter_configuration->time_usec, shapeshifter_configuration->configuration, shapeshifter_configuration->imu_sysid, shapeshifter_configuration->base_sysid, shapeshifter_configuration->top_sysid, shapeshifter_configuration->link_ok, shapeshifter_configuration->safety_stop, shapeshifter_configuration->rolled_distance, shapeshifter_configuration->cobot_sysid, shapeshifter_configuration->frames_withheld, shapeshifter_configuration->max_roll_rate);
}

/**
 * @brief Encode a shapeshifter_configuration struct with provided status structure
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param status MAVLink status structure
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_configuration C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_configuration_encode_status(uint8_t system_id, uint8_t component_id, mavlink_status_t* _status, mavlink_message_t* msg, const mavlink_shapeshifter_configuration_t* shapeshifter_configuration)
{
    return mavlink_msg_shapeshifter_configuration_pack_status(system_id, component_id, _status, msg,  shapeshifter_configuration->time_usec, shapeshifter_configuration->configuration, shapeshifter_configuration->imu_sysid, shapeshifter_configuration->base_sysid, shapeshifter_configuration->top_sysid, shapeshifter_configuration->link_ok, shapeshifter_configuration->safety_stop, shapeshifter_configuration->rolled_distance, shapeshifter_configuration->cobot_sysid, shapeshifter_configuration->frames_withheld, shapeshifter_configuration->max_roll_rate);
}

/**
 * @brief Send a shapeshifter_configuration message
 * @param chan MAVLink channel to send the message
 *
 * @param time_usec [us] Timestamp (vehicle time of the leading Cobot).
 * @param configuration  Current configuration.
 * @param imu_sysid  System id whose IMU leads the rolling controller.
 * @param base_sysid  System id of the base Cobot (0 if not chosen).
 * @param top_sysid  System id of the top Cobot (0 if not chosen).
 * @param link_ok  Bit i set when the link to Cobot i (0-based) is healthy.
 * @param safety_stop  1 while the rolling controller holds zero torque after a fault.
 * @param rolled_distance [m] Distance rolled since the pair docked.
 * @param cobot_sysid  System id of the Cobot on link i (0-based), 0 if none.
 * @param frames_withheld  Frames from the autopilot on link i that the companion did not forward to the GCS since it started (answered in its place, as TIMESYNC, or addressed to the companion): a GCS that counts sequence gaps as lost packets subtracts them.
 * @param max_roll_rate [rad/s] The largest body rate the companion accepts for the rolling pair (ROLL_SETPOINT and ROLL_DISTANCE); 0 if not reported. A GCS refuses larger rates before sending them.
 */
#ifdef MAVLINK_USE_CONVENIENCE_FUNCTIONS

static inline void mavlink_msg_shapeshifter_configuration_send(mavlink_channel_t chan, uint64_t time_usec, uint8_t configuration, uint8_t imu_sysid, uint8_t base_sysid, uint8_t top_sysid, uint8_t link_ok, uint8_t safety_stop, float rolled_distance, const uint8_t *cobot_sysid, const uint32_t *frames_withheld, float max_roll_rate)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_float(buf, 8, rolled_distance);
    _mav_put_uint8_t(buf, 12, configuration);
    _mav_put_uint8_t(buf, 13, imu_sysid);
    _mav_put_uint8_t(buf, 14, base_sysid);
    _mav_put_uint8_t(buf, 15, top_sysid);
    _mav_put_uint8_t(buf, 16, link_ok);
    _mav_put_uint8_t(buf, 17, safety_stop);
    _mav_put_float(buf, 28, max_roll_rate);
    _mav_put_uint8_t_array(buf, 18, cobot_sysid, 2);
    _mav_put_uint32_t_array(buf, 20, frames_withheld, 2);
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION, buf, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_CRC);
#else
    mavlink_shapeshifter_configuration_t packet;
    packet.time_usec = time_usec;
    packet.rolled_distance = rolled_distance;
    packet.configuration = configuration;
    packet.imu_sysid = imu_sysid;
    packet.base_sysid = base_sysid;
    packet.top_sysid = top_sysid;
    packet.link_ok = link_ok;
    packet.safety_stop = safety_stop;
    packet.max_roll_rate = max_roll_rate;
    mav_array_memcpy(packet.cobot_sysid, cobot_sysid, sizeof(uint8_t)*2);
    mav_array_memcpy(packet.frames_withheld, frames_withheld, sizeof(uint32_t)*2);
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION, (const char *)&packet, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_CRC);
#endif
}

/**
 * @brief Send a shapeshifter_configuration message
 * @param chan MAVLink channel to send the message
 * @param struct The MAVLink struct to serialize
 */
static inline void mavlink_msg_shapeshifter_configuration_send_struct(mavlink_channel_t chan, const mavlink_shapeshifter_configuration_t* shapeshifter_configuration)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    mavlink_msg_shapeshifter_configuration_send(chan, shapeshifter_configuration->time_usec, shapeshifter_configuration->configuration, shapeshifter_configuration->imu_sysid, shapeshifter_configuration->base_sysid, shapeshifter_configuration->top_sysid, shapeshifter_configuration->link_ok, shapeshifter_configuration->safety_stop, shapeshifter_configuration->rolled_distance, shapeshifter_configuration->cobot_sysid, shapeshifter_configuration->frames_withheld, shapeshifter_configuration->max_roll_rate);
#else
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION, (const char *)shapeshifter_configuration, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_CRC);
#endif
}

#if MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN <= MAVLINK_MAX_PAYLOAD_LEN
/*
  This variant of _send() can be used to save stack space by reusing
  memory from the receive buffer.  The caller provides a
  mavlink_message_t which is the size of a full mavlink message. This
  is usually the receive buffer for the channel, and allows a reply to an
  incoming message with minimum stack space usage.
 */
static inline void mavlink_msg_shapeshifter_configuration_send_buf(mavlink_message_t *msgbuf, mavlink_channel_t chan,  uint64_t time_usec, uint8_t configuration, uint8_t imu_sysid, uint8_t base_sysid, uint8_t top_sysid, uint8_t link_ok, uint8_t safety_stop, float rolled_distance, const uint8_t *cobot_sysid, const uint32_t *frames_withheld, float max_roll_rate)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char *buf = (char *)msgbuf;
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_float(buf, 8, rolled_distance);
    _mav_put_uint8_t(buf, 12, configuration);
    _mav_put_uint8_t(buf, 13, imu_sysid);
    _mav_put_uint8_t(buf, 14, base_sysid);
    _mav_put_uint8_t(buf, 15, top_sysid);
    _mav_put_uint8_t(buf, 16, link_ok);
    _mav_put_uint8_t(buf, 17, safety_stop);
    _mav_put_float(buf, 28, max_roll_rate);
    _mav_put_uint8_t_array(buf, 18, cobot_sysid, 2);
    _mav_put_uint32_t_array(buf, 20, frames_withheld, 2);
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION, buf, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_CRC);
#else
    mavlink_shapeshifter_configuration_t *packet = (mavlink_shapeshifter_configuration_t *)msgbuf;
    packet->time_usec = time_usec;
    packet->rolled_distance = rolled_distance;
    packet->configuration = configuration;
    packet->imu_sysid = imu_sysid;
    packet->base_sysid = base_sysid;
    packet->top_sysid = top_sysid;
    packet->link_ok = link_ok;
    packet->safety_stop = safety_stop;
    packet->max_roll_rate = max_roll_rate;
    mav_array_memcpy(packet->cobot_sysid, cobot_sysid, sizeof(uint8_t)*2);
    mav_array_memcpy(packet->frames_withheld, frames_withheld, sizeof(uint32_t)*2);
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION, (const char *)packet, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_CRC);
#endif
}
#endif

#endif

// MESSAGE SHAPESHIFTER_CONFIGURATION UNPACKING


/**
 * @brief Get field time_usec from shapeshifter_configuration message
 *
 * @return [us] Timestamp (vehicle time of the leading Cobot).
 */
static inline uint64_t mavlink_msg_shapeshifter_configuration_get_time_usec(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint64_t(msg,  0);
}

/**
 * @brief Get field configuration from shapeshifter_configuration message
 *
 * @return  Current configuration.
 */
static inline uint8_t mavlink_msg_shapeshifter_configuration_get_configuration(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint8_t(msg,  12);
}

/**
 * @brief Get field imu_sysid from shapeshifter_configuration message
 *
 * @return  System id whose IMU leads the rolling controller.
 */
static inline uint8_t mavlink_msg_shapeshifter_configuration_get_imu_sysid(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint8_t(msg,  13);
}

/**
 * @brief Get field base_sysid from shapeshifter_configuration message
 *
 * @return  System id of the base Cobot (0 if not chosen).
 */
static inline uint8_t mavlink_msg_shapeshifter_configuration_get_base_sysid(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint8_t(msg,  14);
}

/**
 * @brief Get field top_sysid from shapeshifter_configuration message
 *
 * @return  System id of the top Cobot (0 if not chosen).
 */
static inline uint8_t mavlink_msg_shapeshifter_configuration_get_top_sysid(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint8_t(msg,  15);
}

/**
 * @brief Get field link_ok from shapeshifter_configuration message
 *
 * @return  Bit i set when the link to Cobot i (0-based) is healthy.
 */
static inline uint8_t mavlink_msg_shapeshifter_configuration_get_link_ok(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint8_t(msg,  16);
}

/**
 * @brief Get field safety_stop from shapeshifter_configuration message
 *
 * @return  1 while the rolling controller holds zero torque after a fault.
 */
static inline uint8_t mavlink_msg_shapeshifter_configuration_get_safety_stop(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint8_t(msg,  17);
}

/**
 * @brief Get field rolled_distance from shapeshifter_configuration message
 *
 * @return [m] Distance rolled since the pair docked.
 */
static inline float mavlink_msg_shapeshifter_configuration_get_rolled_distance(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  8);
}

/**
 * @brief Get field cobot_sysid from shapeshifter_configuration message
 *
 * @return  System id of the Cobot on link i (0-based), 0 if none.
 */
static inline uint16_t mavlink_msg_shapeshifter_configuration_get_cobot_sysid(const mavlink_message_t* msg, uint8_t *cobot_sysid)
{
    return _MAV_RETURN_uint8_t_array(msg, cobot_sysid, 2,  18);
}

/**
 * @brief Get field frames_withheld from shapeshifter_configuration message
 *
 * @return  Frames from the autopilot on link i that the companion did not forward to the GCS since it started (answered in its place, as TIMESYNC, or addressed to the companion): a GCS that counts sequence gaps as lost packets subtracts them.
 */
static inline uint16_t mavlink_msg_shapeshifter_configuration_get_frames_withheld(const mavlink_message_t* msg, uint32_t *frames_withheld)
{
    return _MAV_RETURN_uint32_t_array(msg, frames_withheld, 2,  20);
}

/**
 * @brief Get field max_roll_rate from shapeshifter_configuration message
 *
 * @return [rad/s] The largest body rate the companion accepts for the rolling pair (ROLL_SETPOINT and ROLL_DISTANCE); 0 if not reported. A GCS refuses larger rates before sending them.
 */
static inline float mavlink_msg_shapeshifter_configuration_get_max_roll_rate(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  28);
}

/**
 * @brief Decode a shapeshifter_configuration message into a struct
 *
 * @param msg The message to decode
 * @param shapeshifter_configuration C-struct to decode the message contents into
 */
static inline void mavlink_msg_shapeshifter_configuration_decode(const mavlink_message_t* msg, mavlink_shapeshifter_configuration_t* shapeshifter_configuration)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    shapeshifter_configuration->time_usec = mavlink_msg_shapeshifter_configuration_get_time_usec(msg);
    shapeshifter_configuration->rolled_distance = mavlink_msg_shapeshifter_configuration_get_rolled_distance(msg);
    shapeshifter_configuration->configuration = mavlink_msg_shapeshifter_configuration_get_configuration(msg);
    shapeshifter_configuration->imu_sysid = mavlink_msg_shapeshifter_configuration_get_imu_sysid(msg);
    shapeshifter_configuration->base_sysid = mavlink_msg_shapeshifter_configuration_get_base_sysid(msg);
    shapeshifter_configuration->top_sysid = mavlink_msg_shapeshifter_configuration_get_top_sysid(msg);
    shapeshifter_configuration->link_ok = mavlink_msg_shapeshifter_configuration_get_link_ok(msg);
    shapeshifter_configuration->safety_stop = mavlink_msg_shapeshifter_configuration_get_safety_stop(msg);
    mavlink_msg_shapeshifter_configuration_get_cobot_sysid(msg, shapeshifter_configuration->cobot_sysid);
    mavlink_msg_shapeshifter_configuration_get_frames_withheld(msg, shapeshifter_configuration->frames_withheld);
    shapeshifter_configuration->max_roll_rate = mavlink_msg_shapeshifter_configuration_get_max_roll_rate(msg);
#else
        uint8_t len = msg->len < MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN? msg->len : MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN;
        memset(shapeshifter_configuration, 0, MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION_LEN);
    memcpy(shapeshifter_configuration, _MAV_PAYLOAD(msg), len);
#endif
}
