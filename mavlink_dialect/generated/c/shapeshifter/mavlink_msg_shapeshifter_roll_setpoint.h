#pragma once
// MESSAGE SHAPESHIFTER_ROLL_SETPOINT PACKING

#include <stdint.h>

#define MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT 54102


typedef struct __mavlink_shapeshifter_roll_setpoint_t {
 uint32_t time_boot_ms; /*< [ms] Sender's timestamp.*/
 float body_rate_x; /*< [rad/s] Desired rate about x_P.*/
 float body_rate_y; /*< [rad/s] Desired rate about y_P, the roll axis; positive rolls the pair toward +x_P (v = omega_y l).*/
 float body_rate_z; /*< [rad/s] Desired rate about z_P.*/
 uint8_t target_system; /*<  System id of the companion.*/
 uint8_t target_component; /*<  Component id of the companion.*/
} mavlink_shapeshifter_roll_setpoint_t;

#define MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN 18
#define MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_MIN_LEN 18
#define MAVLINK_MSG_ID_54102_LEN 18
#define MAVLINK_MSG_ID_54102_MIN_LEN 18

#define MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_CRC 65
#define MAVLINK_MSG_ID_54102_CRC 65



#if MAVLINK_COMMAND_24BIT
#define MAVLINK_MESSAGE_INFO_SHAPESHIFTER_ROLL_SETPOINT { \
    54102, \
    "SHAPESHIFTER_ROLL_SETPOINT", \
    6, \
    {  { "target_system", NULL, MAVLINK_TYPE_UINT8_T, 0, 16, offsetof(mavlink_shapeshifter_roll_setpoint_t, target_system) }, \
         { "target_component", NULL, MAVLINK_TYPE_UINT8_T, 0, 17, offsetof(mavlink_shapeshifter_roll_setpoint_t, target_component) }, \
         { "time_boot_ms", NULL, MAVLINK_TYPE_UINT32_T, 0, 0, offsetof(mavlink_shapeshifter_roll_setpoint_t, time_boot_ms) }, \
         { "body_rate_x", NULL, MAVLINK_TYPE_FLOAT, 0, 4, offsetof(mavlink_shapeshifter_roll_setpoint_t, body_rate_x) }, \
         { "body_rate_y", NULL, MAVLINK_TYPE_FLOAT, 0, 8, offsetof(mavlink_shapeshifter_roll_setpoint_t, body_rate_y) }, \
         { "body_rate_z", NULL, MAVLINK_TYPE_FLOAT, 0, 12, offsetof(mavlink_shapeshifter_roll_setpoint_t, body_rate_z) }, \
         } \
}
#else
#define MAVLINK_MESSAGE_INFO_SHAPESHIFTER_ROLL_SETPOINT { \
    "SHAPESHIFTER_ROLL_SETPOINT", \
    6, \
    {  { "target_system", NULL, MAVLINK_TYPE_UINT8_T, 0, 16, offsetof(mavlink_shapeshifter_roll_setpoint_t, target_system) }, \
         { "target_component", NULL, MAVLINK_TYPE_UINT8_T, 0, 17, offsetof(mavlink_shapeshifter_roll_setpoint_t, target_component) }, \
         { "time_boot_ms", NULL, MAVLINK_TYPE_UINT32_T, 0, 0, offsetof(mavlink_shapeshifter_roll_setpoint_t, time_boot_ms) }, \
         { "body_rate_x", NULL, MAVLINK_TYPE_FLOAT, 0, 4, offsetof(mavlink_shapeshifter_roll_setpoint_t, body_rate_x) }, \
         { "body_rate_y", NULL, MAVLINK_TYPE_FLOAT, 0, 8, offsetof(mavlink_shapeshifter_roll_setpoint_t, body_rate_y) }, \
         { "body_rate_z", NULL, MAVLINK_TYPE_FLOAT, 0, 12, offsetof(mavlink_shapeshifter_roll_setpoint_t, body_rate_z) }, \
         } \
}
#endif

/**
 * @brief Pack a shapeshifter_roll_setpoint message
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param msg The MAVLink message to compress the data into
 *
 * @param target_system  System id of the companion.
 * @param target_component  Component id of the companion.
 * @param time_boot_ms [ms] Sender's timestamp.
 * @param body_rate_x [rad/s] Desired rate about x_P.
 * @param body_rate_y [rad/s] Desired rate about y_P, the roll axis; positive rolls the pair toward +x_P (v = omega_y l).
 * @param body_rate_z [rad/s] Desired rate about z_P.
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_roll_setpoint_pack(uint8_t system_id, uint8_t component_id, mavlink_message_t* msg,
                               uint8_t target_system, uint8_t target_component, uint32_t time_boot_ms, float body_rate_x, float body_rate_y, float body_rate_z)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN];
    _mav_put_uint32_t(buf, 0, time_boot_ms);
    _mav_put_float(buf, 4, body_rate_x);
    _mav_put_float(buf, 8, body_rate_y);
    _mav_put_float(buf, 12, body_rate_z);
    _mav_put_uint8_t(buf, 16, target_system);
    _mav_put_uint8_t(buf, 17, target_component);

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN);
#else
    mavlink_shapeshifter_roll_setpoint_t packet;
    packet.time_boot_ms = time_boot_ms;
    packet.body_rate_x = body_rate_x;
    packet.body_rate_y = body_rate_y;
    packet.body_rate_z = body_rate_z;
    packet.target_system = target_system;
    packet.target_component = target_component;

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT;
    return mavlink_finalize_message(msg, system_id, component_id, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_CRC);
}

/**
 * @brief Pack a shapeshifter_roll_setpoint message
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param status MAVLink status structure
 * @param msg The MAVLink message to compress the data into
 *
 * @param target_system  System id of the companion.
 * @param target_component  Component id of the companion.
 * @param time_boot_ms [ms] Sender's timestamp.
 * @param body_rate_x [rad/s] Desired rate about x_P.
 * @param body_rate_y [rad/s] Desired rate about y_P, the roll axis; positive rolls the pair toward +x_P (v = omega_y l).
 * @param body_rate_z [rad/s] Desired rate about z_P.
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_roll_setpoint_pack_status(uint8_t system_id, uint8_t component_id, mavlink_status_t *_status, mavlink_message_t* msg,
                               uint8_t target_system, uint8_t target_component, uint32_t time_boot_ms, float body_rate_x, float body_rate_y, float body_rate_z)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN];
    _mav_put_uint32_t(buf, 0, time_boot_ms);
    _mav_put_float(buf, 4, body_rate_x);
    _mav_put_float(buf, 8, body_rate_y);
    _mav_put_float(buf, 12, body_rate_z);
    _mav_put_uint8_t(buf, 16, target_system);
    _mav_put_uint8_t(buf, 17, target_component);

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN);
#else
    mavlink_shapeshifter_roll_setpoint_t packet;
    packet.time_boot_ms = time_boot_ms;
    packet.body_rate_x = body_rate_x;
    packet.body_rate_y = body_rate_y;
    packet.body_rate_z = body_rate_z;
    packet.target_system = target_system;
    packet.target_component = target_component;

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT;
#if MAVLINK_CRC_EXTRA
    return mavlink_finalize_message_buffer(msg, system_id, component_id, _status, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_CRC);
#else
    return mavlink_finalize_message_buffer(msg, system_id, component_id, _status, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN);
#endif
}

/**
 * @brief Pack a shapeshifter_roll_setpoint message on a channel
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param chan The MAVLink channel this message will be sent over
 * @param msg The MAVLink message to compress the data into
 * @param target_system  System id of the companion.
 * @param target_component  Component id of the companion.
 * @param time_boot_ms [ms] Sender's timestamp.
 * @param body_rate_x [rad/s] Desired rate about x_P.
 * @param body_rate_y [rad/s] Desired rate about y_P, the roll axis; positive rolls the pair toward +x_P (v = omega_y l).
 * @param body_rate_z [rad/s] Desired rate about z_P.
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_roll_setpoint_pack_chan(uint8_t system_id, uint8_t component_id, uint8_t chan,
                               mavlink_message_t* msg,
                                   uint8_t target_system,uint8_t target_component,uint32_t time_boot_ms,float body_rate_x,float body_rate_y,float body_rate_z)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN];
    _mav_put_uint32_t(buf, 0, time_boot_ms);
    _mav_put_float(buf, 4, body_rate_x);
    _mav_put_float(buf, 8, body_rate_y);
    _mav_put_float(buf, 12, body_rate_z);
    _mav_put_uint8_t(buf, 16, target_system);
    _mav_put_uint8_t(buf, 17, target_component);

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN);
#else
    mavlink_shapeshifter_roll_setpoint_t packet;
    packet.time_boot_ms = time_boot_ms;
    packet.body_rate_x = body_rate_x;
    packet.body_rate_y = body_rate_y;
    packet.body_rate_z = body_rate_z;
    packet.target_system = target_system;
    packet.target_component = target_component;

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT;
    return mavlink_finalize_message_chan(msg, system_id, component_id, chan, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_CRC);
}

/**
 * @brief Encode a shapeshifter_roll_setpoint struct
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_roll_setpoint C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_roll_setpoint_encode(uint8_t system_id, uint8_t component_id, mavlink_message_t* msg, const mavlink_shapeshifter_roll_setpoint_t* shapeshifter_roll_setpoint)
{
    return mavlink_msg_shapeshifter_roll_setpoint_pack(system_id, component_id, msg, shapeshifter_roll_setpoint->target_system, shapeshifter_roll_setpoint->target_component, shapeshifter_roll_setpoint->time_boot_ms, shapeshifter_roll_setpoint->body_rate_x, shapeshifter_roll_setpoint->body_rate_y, shapeshifter_roll_setpoint->body_rate_z);
}

/**
 * @brief Encode a shapeshifter_roll_setpoint struct on a channel
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param chan The MAVLink channel this message will be sent over
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_roll_setpoint C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_roll_setpoint_encode_chan(uint8_t system_id, uint8_t component_id, uint8_t chan, mavlink_message_t* msg, const mavlink_shapeshifter_roll_setpoint_t* shapeshifter_roll_setpoint)
{
    return mavlink_msg_shapeshifter_roll_setpoint_pack_chan(system_id, component_id, chan, msg, shapeshifter_roll_setpoint->target_system, shapeshifter_roll_setpoint->target_component, shapeshifter_roll_setpoint->time_boot_ms, shapeshifter_roll_setpoint->body_rate_x, shapeshifter_roll_setpoint->body_rate_y, shapeshifter_roll_setpoint->body_rate_z);
}

/**
 * @brief Encode a shapeshifter_roll_setpoint struct with provided status structure
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param status MAVLink status structure
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_roll_setpoint C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_roll_setpoint_encode_status(uint8_t system_id, uint8_t component_id, mavlink_status_t* _status, mavlink_message_t* msg, const mavlink_shapeshifter_roll_setpoint_t* shapeshifter_roll_setpoint)
{
    return mavlink_msg_shapeshifter_roll_setpoint_pack_status(system_id, component_id, _status, msg,  shapeshifter_roll_setpoint->target_system, shapeshifter_roll_setpoint->target_component, shapeshifter_roll_setpoint->time_boot_ms, shapeshifter_roll_setpoint->body_rate_x, shapeshifter_roll_setpoint->body_rate_y, shapeshifter_roll_setpoint->body_rate_z);
}

/**
 * @brief Send a shapeshifter_roll_setpoint message
 * @param chan MAVLink channel to send the message
 *
 * @param target_system  System id of the companion.
 * @param target_component  Component id of the companion.
 * @param time_boot_ms [ms] Sender's timestamp.
 * @param body_rate_x [rad/s] Desired rate about x_P.
 * @param body_rate_y [rad/s] Desired rate about y_P, the roll axis; positive rolls the pair toward +x_P (v = omega_y l).
 * @param body_rate_z [rad/s] Desired rate about z_P.
 */
#ifdef MAVLINK_USE_CONVENIENCE_FUNCTIONS

static inline void mavlink_msg_shapeshifter_roll_setpoint_send(mavlink_channel_t chan, uint8_t target_system, uint8_t target_component, uint32_t time_boot_ms, float body_rate_x, float body_rate_y, float body_rate_z)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN];
    _mav_put_uint32_t(buf, 0, time_boot_ms);
    _mav_put_float(buf, 4, body_rate_x);
    _mav_put_float(buf, 8, body_rate_y);
    _mav_put_float(buf, 12, body_rate_z);
    _mav_put_uint8_t(buf, 16, target_system);
    _mav_put_uint8_t(buf, 17, target_component);

    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT, buf, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_CRC);
#else
    mavlink_shapeshifter_roll_setpoint_t packet;
    packet.time_boot_ms = time_boot_ms;
    packet.body_rate_x = body_rate_x;
    packet.body_rate_y = body_rate_y;
    packet.body_rate_z = body_rate_z;
    packet.target_system = target_system;
    packet.target_component = target_component;

    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT, (const char *)&packet, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_CRC);
#endif
}

/**
 * @brief Send a shapeshifter_roll_setpoint message
 * @param chan MAVLink channel to send the message
 * @param struct The MAVLink struct to serialize
 */
static inline void mavlink_msg_shapeshifter_roll_setpoint_send_struct(mavlink_channel_t chan, const mavlink_shapeshifter_roll_setpoint_t* shapeshifter_roll_setpoint)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    mavlink_msg_shapeshifter_roll_setpoint_send(chan, shapeshifter_roll_setpoint->target_system, shapeshifter_roll_setpoint->target_component, shapeshifter_roll_setpoint->time_boot_ms, shapeshifter_roll_setpoint->body_rate_x, shapeshifter_roll_setpoint->body_rate_y, shapeshifter_roll_setpoint->body_rate_z);
#else
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT, (const char *)shapeshifter_roll_setpoint, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_CRC);
#endif
}

#if MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN <= MAVLINK_MAX_PAYLOAD_LEN
/*
  This variant of _send() can be used to save stack space by reusing
  memory from the receive buffer.  The caller provides a
  mavlink_message_t which is the size of a full mavlink message. This
  is usually the receive buffer for the channel, and allows a reply to an
  incoming message with minimum stack space usage.
 */
static inline void mavlink_msg_shapeshifter_roll_setpoint_send_buf(mavlink_message_t *msgbuf, mavlink_channel_t chan,  uint8_t target_system, uint8_t target_component, uint32_t time_boot_ms, float body_rate_x, float body_rate_y, float body_rate_z)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char *buf = (char *)msgbuf;
    _mav_put_uint32_t(buf, 0, time_boot_ms);
    _mav_put_float(buf, 4, body_rate_x);
    _mav_put_float(buf, 8, body_rate_y);
    _mav_put_float(buf, 12, body_rate_z);
    _mav_put_uint8_t(buf, 16, target_system);
    _mav_put_uint8_t(buf, 17, target_component);

    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT, buf, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_CRC);
#else
    mavlink_shapeshifter_roll_setpoint_t *packet = (mavlink_shapeshifter_roll_setpoint_t *)msgbuf;
    packet->time_boot_ms = time_boot_ms;
    packet->body_rate_x = body_rate_x;
    packet->body_rate_y = body_rate_y;
    packet->body_rate_z = body_rate_z;
    packet->target_system = target_system;
    packet->target_component = target_component;

    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT, (const char *)packet, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_CRC);
#endif
}
#endif

#endif

// MESSAGE SHAPESHIFTER_ROLL_SETPOINT UNPACKING


/**
 * @brief Get field target_system from shapeshifter_roll_setpoint message
 *
 * @return  System id of the companion.
 */
static inline uint8_t mavlink_msg_shapeshifter_roll_setpoint_get_target_system(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint8_t(msg,  16);
}

/**
 * @brief Get field target_component from shapeshifter_roll_setpoint message
 *
 * @return  Component id of the companion.
 */
static inline uint8_t mavlink_msg_shapeshifter_roll_setpoint_get_target_component(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint8_t(msg,  17);
}

/**
 * @brief Get field time_boot_ms from shapeshifter_roll_setpoint message
 *
 * @return [ms] Sender's timestamp.
 */
static inline uint32_t mavlink_msg_shapeshifter_roll_setpoint_get_time_boot_ms(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint32_t(msg,  0);
}

/**
 * @brief Get field body_rate_x from shapeshifter_roll_setpoint message
 *
 * @return [rad/s] Desired rate about x_P.
 */
static inline float mavlink_msg_shapeshifter_roll_setpoint_get_body_rate_x(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  4);
}

/**
 * @brief Get field body_rate_y from shapeshifter_roll_setpoint message
 *
 * @return [rad/s] Desired rate about y_P, the roll axis; positive rolls the pair toward +x_P (v = omega_y l).
 */
static inline float mavlink_msg_shapeshifter_roll_setpoint_get_body_rate_y(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  8);
}

/**
 * @brief Get field body_rate_z from shapeshifter_roll_setpoint message
 *
 * @return [rad/s] Desired rate about z_P.
 */
static inline float mavlink_msg_shapeshifter_roll_setpoint_get_body_rate_z(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  12);
}

/**
 * @brief Decode a shapeshifter_roll_setpoint message into a struct
 *
 * @param msg The message to decode
 * @param shapeshifter_roll_setpoint C-struct to decode the message contents into
 */
static inline void mavlink_msg_shapeshifter_roll_setpoint_decode(const mavlink_message_t* msg, mavlink_shapeshifter_roll_setpoint_t* shapeshifter_roll_setpoint)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    shapeshifter_roll_setpoint->time_boot_ms = mavlink_msg_shapeshifter_roll_setpoint_get_time_boot_ms(msg);
    shapeshifter_roll_setpoint->body_rate_x = mavlink_msg_shapeshifter_roll_setpoint_get_body_rate_x(msg);
    shapeshifter_roll_setpoint->body_rate_y = mavlink_msg_shapeshifter_roll_setpoint_get_body_rate_y(msg);
    shapeshifter_roll_setpoint->body_rate_z = mavlink_msg_shapeshifter_roll_setpoint_get_body_rate_z(msg);
    shapeshifter_roll_setpoint->target_system = mavlink_msg_shapeshifter_roll_setpoint_get_target_system(msg);
    shapeshifter_roll_setpoint->target_component = mavlink_msg_shapeshifter_roll_setpoint_get_target_component(msg);
#else
        uint8_t len = msg->len < MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN? msg->len : MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN;
        memset(shapeshifter_roll_setpoint, 0, MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT_LEN);
    memcpy(shapeshifter_roll_setpoint, _MAV_PAYLOAD(msg), len);
#endif
}
