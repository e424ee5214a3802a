#pragma once
// MESSAGE SHAPESHIFTER_MOTOR_COMMAND PACKING

#include <stdint.h>

#define MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND 54103


typedef struct __mavlink_shapeshifter_motor_command_t {
 uint64_t time_usec; /*< [us] Sender's timestamp (vehicle time in simulation).*/
 uint32_t seq; /*<  Sequence number, +1 per command to this Cobot; lets the receiver count losses.*/
 float rotor_speed[4]; /*< [rad/s] Rotor speeds in PX4 motor order (1..4), each >= 0.*/
 uint8_t target_system; /*<  System id of the Cobot.*/
 uint8_t target_component; /*<  Component id of the autopilot.*/
 uint8_t flags; /*<  Command flags.*/
} mavlink_shapeshifter_motor_command_t;

#define MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN 31
#define MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_MIN_LEN 31
#define MAVLINK_MSG_ID_54103_LEN 31
#define MAVLINK_MSG_ID_54103_MIN_LEN 31

#define MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_CRC 130
#define MAVLINK_MSG_ID_54103_CRC 130

#define MAVLINK_MSG_SHAPESHIFTER_MOTOR_COMMAND_FIELD_ROTOR_SPEED_LEN 4

#if MAVLINK_COMMAND_24BIT
#define MAVLINK_MESSAGE_INFO_SHAPESHIFTER_MOTOR_COMMAND { \
    54103, \
    "SHAPESHIFTER_MOTOR_COMMAND", \
    6, \
    {  { "target_system", NULL, MAVLINK_TYPE_UINT8_T, 0, 28, offsetof(mavlink_shapeshifter_motor_command_t, target_system) }, \
         { "target_component", NULL, MAVLINK_TYPE_UINT8_T, 0, 29, offsetof(mavlink_shapeshifter_motor_command_t, target_component) }, \
         { "time_usec", NULL, MAVLINK_TYPE_UINT64_T, 0, 0, offsetof(mavlink_shapeshifter_motor_command_t, time_usec) }, \
         { "seq", NULL, MAVLINK_TYPE_UINT32_T, 0, 8, offsetof(mavlink_shapeshifter_motor_command_t, seq) }, \
         { "rotor_speed", NULL, MAVLINK_TYPE_FLOAT, 4, 12, offsetof(mavlink_shapeshifter_motor_command_t, rotor_speed) }, \
         { "flags", NULL, MAVLINK_TYPE_UINT8_T, 0, 30, offsetof(mavlink_shapeshifter_motor_command_t, flags) }, \
         } \
}
#else
#define MAVLINK_MESSAGE_INFO_SHAPESHIFTER_MOTOR_COMMAND { \
    "SHAPESHIFTER_MOTOR_COMMAND", \
    6, \
    {  { "target_system", NULL, MAVLINK_TYPE_UINT8_T, 0, 28, offsetof(mavlink_shapeshifter_motor_command_t, target_system) }, \
         { "target_component", NULL, MAVLINK_TYPE_UINT8_T, 0, 29, offsetof(mavlink_shapeshifter_motor_command_t, target_component) }, \
         { "time_usec", NULL, MAVLINK_TYPE_UINT64_T, 0, 0, offsetof(mavlink_shapeshifter_motor_command_t, time_usec) }, \
         { "seq", NULL, MAVLINK_TYPE_UINT32_T, 0, 8, offsetof(mavlink_shapeshifter_motor_command_t, seq) }, \
         { "rotor_speed", NULL, MAVLINK_TYPE_FLOAT, 4, 12, offsetof(mavlink_shapeshifter_motor_command_t, rotor_speed) }, \
         { "flags", NULL, MAVLINK_TYPE_UINT8_T, 0, 30, offsetof(mavlink_shapeshifter_motor_command_t, flags) }, \
         } \
}
#endif

/**
 * @brief Pack a shapeshifter_motor_command message
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param msg The MAVLink message to compress the data into
 *
 * @param target_system  System id of the Cobot.
 * @param target_component  Component id of the autopilot.
 * @param time_usec [us] Sender's timestamp (vehicle time in simulation).
 * @param seq  Sequence number, +1 per command to this Cobot; lets the receiver count losses.
 * @param rotor_speed [rad/s] Rotor speeds in PX4 motor order (1..4), each >= 0.
 * @param flags  Command flags.
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_motor_command_pack(uint8_t system_id, uint8_t component_id, mavlink_message_t* msg,
                               uint8_t target_system, uint8_t target_component, uint64_t time_usec, uint32_t seq, const float *rotor_speed, uint8_t flags)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_uint32_t(buf, 8, seq);
    _mav_put_uint8_t(buf, 28, target_system);
    _mav_put_uint8_t(buf, 29, target_component);
    _mav_put_uint8_t(buf, 30, flags);
    _mav_put_float_array(buf, 12, rotor_speed, 4);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN);
#else
    mavlink_shapeshifter_motor_command_t packet;
    packet.time_usec = time_usec;
    packet.seq = seq;
    packet.target_system = target_system;
    packet.target_component = target_component;
    packet.flags = flags;
    mav_array_memcpy(packet.rotor_speed, rotor_speed, sizeof(float)*4);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND;
    return mavlink_finalize_message(msg, system_id, component_id, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_CRC);
}

/**
 * @brief Pack a shapeshifter_motor_command message
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param status MAVLink status structure
 * @param msg The MAVLink message to compress the data into
 *
 * @param target_system  System id of the Cobot.
 * @param target_component  Component id of the autopilot.
 * @param time_usec [us] Sender's timestamp (vehicle time in simulation).
 * @param seq  Sequence number, +1 per command to this Cobot; lets the receiver count losses.
 * @param rotor_speed [rad/s] Rotor speeds in PX4 motor order (1..4), each >= 0.
 * @param flags  Command flags.
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_motor_command_pack_status(uint8_t system_id, uint8_t component_id, mavlink_status_t *_status, mavlink_message_t* msg,
                               uint8_t target_system, uint8_t target_component, uint64_t time_usec, uint32_t seq, const float *rotor_speed, uint8_t flags)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_uint32_t(buf, 8, seq);
    _mav_put_uint8_t(buf, 28, target_system);
    _mav_put_uint8_t(buf, 29, target_component);
    _mav_put_uint8_t(buf, 30, flags);
    _mav_put_float_array(buf, 12, rotor_speed, 4);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN);
#else
    mavlink_shapeshifter_motor_command_t packet;
    packet.time_usec = time_usec;
    packet.seq = seq;
    packet.target_system = target_system;
    packet.target_component = target_component;
    packet.flags = flags;
    mav_array_memcpy(packet.rotor_speed, rotor_speed, sizeof(float)*4);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND;
#if MAVLINK_CRC_EXTRA
    return mavlink_finalize_message_buffer(msg, system_id, component_id, _status, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_CRC);
#else
    return mavlink_finalize_message_buffer(msg, system_id, component_id, _status, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN);
#endif
}

/**
 * @brief Pack a shapeshifter_motor_command message on a channel
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param chan The MAVLink channel this message will be sent over
 * @param msg The MAVLink message to compress the data into
 * @param target_system  System id of the Cobot.
 * @param target_component  Component id of the autopilot.
 * @param time_usec [us] Sender's timestamp (vehicle time in simulation).
 * @param seq  Sequence number, +1 per command to this Cobot; lets the receiver count losses.
 * @param rotor_speed [rad/s] Rotor speeds in PX4 motor order (1..4), each >= 0.
 * @param flags  Command flags.
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_motor_command_pack_chan(uint8_t system_id, uint8_t component_id, uint8_t chan,
                               mavlink_message_t* msg,
                                   uint8_t target_system,uint8_t target_component,uint64_t time_usec,uint32_t seq,const float *rotor_speed,uint8_t flags)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_uint32_t(buf, 8, seq);
    _mav_put_uint8_t(buf, 28, target_system);
    _mav_put_uint8_t(buf, 29, target_component);
    _mav_put_uint8_t(buf, 30, flags);
    _mav_put_float_array(buf, 12, rotor_speed, 4);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN);
#else
    mavlink_shapeshifter_motor_command_t packet;
    packet.time_usec = time_usec;
    packet.seq = seq;
    packet.target_system = target_system;
    packet.target_component = target_component;
    packet.flags = flags;
    mav_array_memcpy(packet.rotor_speed, rotor_speed, sizeof(float)*4);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND;
    return mavlink_finalize_message_chan(msg, system_id, component_id, chan, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_CRC);
}

/**
 * @brief Encode a shapeshifter_motor_command struct
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_motor_command C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_motor_command_encode(uint8_t system_id, uint8_t component_id, mavlink_message_t* msg, const mavlink_shapeshifter_motor_command_t* shapeshifter_motor_command)
{
    return mavlink_msg_shapeshifter_motor_command_pack(system_id, component_id, msg, shapeshifter_motor_command->target_system, shapeshifter_motor_command->target_component, shapeshifter_motor_command->time_usec, shapeshifter_motor_command->seq, shapeshifter_motor_command->rotor_speed, shapeshifter_motor_command->flags);
}

/**
 * @brief Encode a shapeshifter_motor_command struct on a channel
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param chan The MAVLink channel this message will be sent over
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_motor_command C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_motor_command_encode_chan(uint8_t system_id, uint8_t component_id, uint8_t chan, mavlink_message_t* msg, const mavlink_shapeshifter_motor_command_t* shapeshifter_motor_command)
{
    return mavlink_msg_shapeshifter_motor_command_pack_chan(system_id, component_id, chan, msg, shapeshifter_motor_command->target_system, shapeshifter_motor_command->target_component, shapeshifter_motor_command->time_usec, shapeshifter_motor_command->seq, shapeshifter_motor_command->rotor_speed, shapeshifter_motor_command->flags);
}

/**
 * @brief Encode a shapeshifter_motor_command struct with provided status structure
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param status MAVLink status structure
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_motor_command C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_motor_command_encode_status(uint8_t system_id, uint8_t component_id, mavlink_status_t* _status, mavlink_message_t* msg, const mavlink_shapeshifter_motor_command_t* shapeshifter_motor_command)
{
    return mavlink_msg_shapeshifter_motor_command_pack_status(system_id, component_id, _status, msg,  shapeshifter_motor_command->target_system, shapeshifter_motor_command->target_component, shapeshifter_motor_command->time_usec, shapeshifter_motor_command->seq, shapeshifter_motor_command->rotor_speed, shapeshifter_motor_command->flags);
}

/**
 * @brief Send a shapeshifter_motor_command message
 * @param chan MAVLink channel to send the message
 *
 * @param target_system  System id of the Cobot.
 * @param target_component  Component id of the autopilot.
 * @param time_usec [us] Sender's timestamp (vehicle time in simulation).
 * @param seq  Sequence number, +1 per command to this Cobot; lets the receiver count losses.
 * @param rotor_speed [rad/s] Rotor speeds in PX4 motor order (1..4), each >= 0.
 * @param flags  Command flags.
 */
#ifdef MAVLINK_USE_CONVENIENCE_FUNCTIONS

static inline void mavlink_msg_shapeshifter_motor_command_send(mavlink_channel_t chan, uint8_t target_system, uint8_t target_component, uint64_t time_usec, uint32_t seq, const float *rotor_speed, uint8_t flags)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_uint32_t(buf, 8, seq);
    _mav_put_uint8_t(buf, 28, target_system);
    _mav_put_uint8_t(buf, 29, target_component);
    _mav_put_uint8_t(buf, 30, flags);
    _mav_put_float_array(buf, 12, rotor_speed, 4);
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND, buf, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_CRC);
#else
    mavlink_shapeshifter_motor_command_t packet;
    packet.time_usec = time_usec;
    packet.seq = seq;
    packet.target_system = target_system;
    packet.target_component = target_component;
    packet.flags = flags;
    mav_array_memcpy(packet.rotor_speed, rotor_speed, sizeof(float)*4);
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND, (const char *)&packet, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_CRC);
#endif
}

/**
 * @brief Send a shapeshifter_motor_command message
 * @param chan MAVLink channel to send the message
 * @param struct The MAVLink struct to serialize
 */
static inline void mavlink_msg_shapeshifter_motor_command_send_struct(mavlink_channel_t chan, const mavlink_shapeshifter_motor_command_t* shapeshifter_motor_command)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    mavlink_msg_shapeshifter_motor_command_send(chan, shapeshifter_motor_command->target_system, shapeshifter_motor_command->target_component, shapeshifter_motor_command->time_usec, shapeshifter_motor_command->seq, shapeshifter_motor_command->rotor_speed, shapeshifter_motor_command->flags);
#else
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND, (const char *)shapeshifter_motor_command, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_CRC);
#endif
}

#if MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN <= MAVLINK_MAX_PAYLOAD_LEN
/*
  This variant of _send() can be used to save stack space by reusing
  memory from the receive buffer.  The caller provides a
  mavlink_message_t which is the size of a full mavlink message. This
  is usually the receive buffer for the channel, and allows a reply to an
  incoming message with minimum stack space usage.
 */
static inline void mavlink_msg_shapeshifter_motor_command_send_buf(mavlink_message_t *msgbuf, mavlink_channel_t chan,  uint8_t target_system, uint8_t target_component, uint64_t time_usec, uint32_t seq, const float *rotor_speed, uint8_t flags)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char *buf = (char *)msgbuf;
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_uint32_t(buf, 8, seq);
    _mav_put_uint8_t(buf, 28, target_system);
    _mav_put_uint8_t(buf, 29, target_component);
    _mav_put_uint8_t(buf, 30, flags);
    _mav_put_float_array(buf, 12, rotor_speed, 4);
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND, buf, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_CRC);
#else
    mavlink_shapeshifter_motor_command_t *packet = (mavlink_shapeshifter_motor_command_t *)msgbuf;
    packet->time_usec = time_usec;
    packet->seq = seq;
    packet->target_system = target_system;
    packet->target_component = target_component;
    packet->flags = flags;
    mav_array_memcpy(packet->rotor_speed, rotor_speed, sizeof(float)*4);
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND, (const char *)packet, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_CRC);
#endif
}
#endif

#endif

// MESSAGE SHAPESHIFTER_MOTOR_COMMAND UNPACKING


/**
 * @brief Get field target_system from shapeshifter_motor_command message
 *
 * @return  System id of the Cobot.
 */
static inline uint8_t mavlink_msg_shapeshifter_motor_command_get_target_system(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint8_t(msg,  28);
}

/**
 * @brief Get field target_component from shapeshifter_motor_command message
 *
 * @return  Component id of the autopilot.
 */
static inline uint8_t mavlink_msg_shapeshifter_motor_command_get_target_component(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint8_t(msg,  29);
}

/**
 * @brief Get field time_usec from shapeshifter_motor_command message
 *
 * @return [us] Sender's timestamp (vehicle time in simulation).
 */
static inline uint64_t mavlink_msg_shapeshifter_motor_command_get_time_usec(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint64_t(msg,  0);
}

/**
 * @brief Get field seq from shapeshifter_motor_command message
 *
 * @return  Sequence number, +1 per command to this Cobot; lets the receiver count losses.
 */
static inline uint32_t mavlink_msg_shapeshifter_motor_command_get_seq(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint32_t(msg,  8);
}

/**
 * @brief Get field rotor_speed from shapeshifter_motor_command message
 *
 * @return [rad/s] Rotor speeds in PX4 motor order (1..4), each >= 0.
 */
static inline uint16_t mavlink_msg_shapeshifter_motor_command_get_rotor_speed(const mavlink_message_t* msg, float *rotor_speed)
{
    return _MAV_RETURN_float_array(msg, rotor_speed, 4,  12);
}

/**
 * @brief Get field flags from shapeshifter_motor_command message
 *
 * @return  Command flags.
 */
static inline uint8_t mavlink_msg_shapeshifter_motor_command_get_flags(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint8_t(msg,  30);
}

/**
 * @brief Decode a shapeshifter_motor_command message into a struct
 *
 * @param msg The message to decode
 * @param shapeshifter_motor_command C-struct to decode the message contents into
 */
static inline void mavlink_msg_shapeshifter_motor_command_decode(const mavlink_message_t* msg, mavlink_shapeshifter_motor_command_t* shapeshifter_motor_command)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    shapeshifter_motor_command->time_usec = mavlink_msg_shapeshifter_motor_command_get_time_usec(msg);
    shapeshifter_motor_command->seq = mavlink_msg_shapeshifter_motor_command_get_seq(msg);
    mavlink_msg_shapeshifter_motor_command_get_rotor_speed(msg, shapeshifter_motor_command->rotor_speed);
    shapeshifter_motor_command->target_system = mavlink_msg_shapeshifter_motor_command_get_target_system(msg);
    shapeshifter_motor_command->target_component = mavlink_msg_shapeshifter_motor_command_get_target_component(msg);
    shapeshifter_motor_command->flags = mavlink_msg_shapeshifter_motor_command_get_flags(msg);
#else
        uint8_t len = msg->len < MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN? msg->len : MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN;
        memset(shapeshifter_motor_command, 0, MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND_LEN);
    memcpy(shapeshifter_motor_command, _MAV_PAYLOAD(msg), len);
#endif
}
