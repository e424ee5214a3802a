#pragma once
// MESSAGE SHAPESHIFTER_ENERGY_STATUS PACKING

#include <stdint.h>

#define MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS 54104


typedef struct __mavlink_shapeshifter_energy_status_t {
 uint64_t time_usec; /*< [us] Timestamp (time since system boot).*/
 float electrical_power; /*< [W] Electrical power drawn by the rotors now.*/
 float energy_used; /*< [hJ] Energy drawn since boot [hJ = 100 J].*/
 float energy_remaining; /*< [hJ] Energy left in the battery [hJ = 100 J].*/
 float range_roll; /*< [m] Estimated range left rolling at the optimal speed (NaN if unknown).*/
 float range_fly; /*< [m] Estimated range left flying at the optimal speed (NaN if unknown).*/
} mavlink_shapeshifter_energy_status_t;

#define MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN 28
#define MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_MIN_LEN 28
#define MAVLINK_MSG_ID_54104_LEN 28
#define MAVLINK_MSG_ID_54104_MIN_LEN 28

#define MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_CRC 202
#define MAVLINK_MSG_ID_54104_CRC 202



#if MAVLINK_COMMAND_24BIT
#define MAVLINK_MESSAGE_INFO_SHAPESHIFTER_ENERGY_STATUS { \
    54104, \
    "SHAPESHIFTER_ENERGY_STATUS", \
    6, \
    {  { "time_usec", NULL, MAVLINK_TYPE_UINT64_T, 0, 0, offsetof(mavlink_shapeshifter_energy_status_t, time_usec) }, \
         { "electrical_power", NULL, MAVLINK_TYPE_FLOAT, 0, 8, offsetof(mavlink_shapeshifter_energy_status_t, electrical_power) }, \
         { "energy_used", NULL, MAVLINK_TYPE_FLOAT, 0, 12, offsetof(mavlink_shapeshifter_energy_status_t, energy_used) }, \
         { "energy_remaining", NULL, MAVLINK_TYPE_FLOAT, 0, 16, offsetof(mavlink_shapeshifter_energy_status_t, energy_remaining) }, \
         { "range_roll", NULL, MAVLINK_TYPE_FLOAT, 0, 20, offsetof(mavlink_shapeshifter_energy_status_t, range_roll) }, \
         { "range_fly", NULL, MAVLINK_TYPE_FLOAT, 0, 24, offsetof(mavlink_shapeshifter_energy_status_t, range_fly) }, \
         } \
}
#else
#define MAVLINK_MESSAGE_INFO_SHAPESHIFTER_ENERGY_STATUS { \
    "SHAPESHIFTER_ENERGY_STATUS", \
    6, \
    {  { "time_usec", NULL, MAVLINK_TYPE_UINT64_T, 0, 0, offsetof(mavlink_shapeshifter_energy_status_t, time_usec) }, \
         { "electrical_power", NULL, MAVLINK_TYPE_FLOAT, 0, 8, offsetof(mavlink_shapeshifter_energy_status_t, electrical_power) }, \
         { "energy_used", NULL, MAVLINK_TYPE_FLOAT, 0, 12, offsetof(mavlink_shapeshifter_energy_status_t, energy_used) }, \
         { "energy_remaining", NULL, MAVLINK_TYPE_FLOAT, 0, 16, offsetof(mavlink_shapeshifter_energy_status_t, energy_remaining) }, \
         { "range_roll", NULL, MAVLINK_TYPE_FLOAT, 0, 20, offsetof(mavlink_shapeshifter_energy_status_t, range_roll) }, \
         { "range_fly", NULL, MAVLINK_TYPE_FLOAT, 0, 24, offsetof(mavlink_shapeshifter_energy_status_t, range_fly) }, \
         } \
}
#endif

/**
 * @brief Pack a shapeshifter_energy_status message
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param msg The MAVLink message to compress the data into
 *
 * @param time_usec [us] Timestamp (time since system boot).
 * @param electrical_power [W] Electrical power drawn by the rotors now.
 * @param energy_used [hJ] Energy drawn since boot [hJ = 100 J].
 * @param energy_remaining [hJ] Energy left in the battery [hJ = 100 J].
 * @param range_roll [m] Estimated range left rolling at the optimal speed (NaN if unknown).
 * @param range_fly [m] Estimated range left flying at the optimal speed (NaN if unknown).
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_energy_status_pack(uint8_t system_id, uint8_t component_id, mavlink_message_t* msg,
                               uint64_t time_usec, float electrical_power, float energy_used, float energy_remaining, float range_roll, float range_fly)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_float(buf, 8, electrical_power);
    _mav_put_float(buf, 12, energy_used);
    _mav_put_float(buf, 16, energy_remaining);
    _mav_put_float(buf, 20, range_roll);
    _mav_put_float(buf, 24, range_fly);

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN);
#else
    mavlink_shapeshifter_energy_status_t packet;
    packet.time_usec = time_usec;
    packet.electrical_power = electrical_power;
    packet.energy_used = energy_used;
    packet.energy_remaining = energy_remaining;
    packet.range_roll = range_roll;
    packet.range_fly = range_fly;

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS;
    return mavlink_finalize_message(msg, system_id, component_id, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_CRC);
}

/**
 * @brief Pack a shapeshifter_energy_status message
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param status MAVLink status structure
 * @param msg The MAVLink message to compress the data into
 *
 * @param time_usec [us] Timestamp (time since system boot).
 * @param electrical_power [W] Electrical power drawn by the rotors now.
 * @param energy_used [hJ] Energy drawn since boot [hJ = 100 J].
 * @param energy_remaining [hJ] Energy left in the battery [hJ = 100 J].
 * @param range_roll [m] Estimated range left rolling at the optimal speed (NaN if unknown).
 * @param range_fly [m] Estimated range left flying at the optimal speed (NaN if unknown).
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_energy_status_pack_status(uint8_t system_id, uint8_t component_id, mavlink_status_t *_status, mavlink_message_t* msg,
                               uint64_t time_usec, float electrical_power, float energy_used, float energy_remaining, float range_roll, float range_fly)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_float(buf, 8, electrical_power);
    _mav_put_float(buf, 12, energy_used);
    _mav_put_float(buf, 16, energy_remaining);
    _mav_put_float(buf, 20, range_roll);
    _mav_put_float(buf, 24, range_fly);

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN);
#else
    mavlink_shapeshifter_energy_status_t packet;
    packet.time_usec = time_usec;
    packet.electrical_power = electrical_power;
    packet.energy_used = energy_used;
    packet.energy_remaining = energy_remaining;
    packet.range_roll = range_roll;
    packet.range_fly = range_fly;

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS;
#if MAVLINK_CRC_EXTRA
    return mavlink_finalize_message_buffer(msg, system_id, component_id, _status, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_CRC);
#else
    return mavlink_finalize_message_buffer(msg, system_id, component_id, _status, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN);
#endif
}

/**
 * @brief Pack a shapeshifter_energy_status message on a channel
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param chan The MAVLink channel this message will be sent over
 * @param msg The MAVLink message to compress the data into
 * @param time_usec [us] Timestamp (time since system boot).
 * @param electrical_power [W] Electrical power drawn by the rotors now.
 * @param energy_used [hJ] Energy drawn since boot [hJ = 100 J].
 * @param energy_remaining [hJ] Energy left in the battery [hJ = 100 J].
 * @param range_roll [m] Estimated range left rolling at the optimal speed (NaN if unknown).
 * @param range_fly [m] Estimated range left flying at the optimal speed (NaN if unknown).
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_energy_status_pack_chan(uint8_t system_id, uint8_t component_id, uint8_t chan,
                               mavlink_message_t* msg,
                                   uint64_t time_usec,float electrical_power,float energy_used,float energy_remaining,float range_roll,float range_fly)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_float(buf, 8, electrical_power);
    _mav_put_float(buf, 12, energy_used);
    _mav_put_float(buf, 16, energy_remaining);
    _mav_put_float(buf, 20, range_roll);
    _mav_put_float(buf, 24, range_fly);

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN);
#else
    mavlink_shapeshifter_energy_status_t packet;
    packet.time_usec = time_usec;
    packet.electrical_power = electrical_power;
    packet.energy_used = energy_used;
    packet.energy_remaining = energy_remaining;
    packet.range_roll = range_roll;
    packet.range_fly = range_fly;

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS;
    return mavlink_finalize_message_chan(msg, system_id, component_id, chan, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_CRC);
}

/**
 * @brief Encode a shapeshifter_energy_status struct
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_energy_status C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_energy_status_encode(uint8_t system_id, uint8_t component_id, mavlink_message_t* msg, const mavlink_shapeshifter_energy_status_t* shapeshifter_energy_status)
{
    return mavlink_msg_shapeshifter_energy_status_pack(system_id, component_id, msg, shapeshifter_energy_status->time_usec, shapeshifter_energy_status->electrical_power, shapeshifter_energy_status->energy_used, shapeshifter_energy_status->energy_remaining, shapeshifter_energy_status->range_roll, shapeshifter_energy_status->range_fly);
}

/**
 * @brief Encode a shapeshifter_energy_status struct on a channel
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param chan The MAVLink channel this message will be sent over
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_energy_status C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_energy_status_encode_chan(uint8_t system_id, uint8_t component_id, uint8_t chan, mavlink_message_t* msg, const mavlink_shapeshifter_energy_status_t* shapeshifter_energy_status)
{
    return mavlink_msg_shapeshifter_energy_status_pack_chan(system_id, component_id, chan, msg, shapeshifter_energy_status->time_usec, shapeshifter_energy_status->electrical_power, shapeshifter_energy_status->energy_used, shapeshifter_energy_status->energy_remaining, shapeshifter_energy_status->range_roll, shapeshifter_energy_status->range_fly);
}

/**
 * @brief Encode a shapeshifter_energy_status struct with provided status structure
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param status MAVLink status structure
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_energy_status C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_energy_status_encode_status(uint8_t system_id, uint8_t component_id, mavlink_status_t* _status, mavlink_message_t* msg, const mavlink_shapeshifter_energy_status_t* shapeshifter_energy_status)
{
    return mavlink_msg_shapeshifter_energy_status_pack_status(system_id, component_id, _status, msg,  shapeshifter_energy_status->time_usec, shapeshifter_energy_status->electrical_power, shapeshifter_energy_status->energy_used, shapeshifter_energy_status->energy_remaining, shapeshifter_energy_status->range_roll, shapeshifter_energy_status->range_fly);
}

/**
 * @brief Send a shapeshifter_energy_status message
 * @param chan MAVLink channel to send the message
 *
 * @param time_usec [us] Timestamp (time since system boot).
 * @param electrical_power [W] Electrical power drawn by the rotors now.
 * @param energy_used [hJ] Energy drawn since boot [hJ = 100 J].
 * @param energy_remaining [hJ] Energy left in the battery [hJ = 100 J].
 * @param range_roll [m] Estimated range left rolling at the optimal speed (NaN if unknown).
 * @param range_fly [m] Estimated range left flying at the optimal speed (NaN if unknown).
 */
#ifdef MAVLINK_USE_CONVENIENCE_FUNCTIONS

static inline void mavlink_msg_shapeshifter_energy_status_send(mavlink_channel_t chan, uint64_t time_usec, float electrical_power, float energy_used, float energy_remaining, float range_roll, float range_fly)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_float(buf, 8, electrical_power);
    _mav_put_float(buf, 12, energy_used);
    _mav_put_float(buf, 16, energy_remaining);
    _mav_put_float(buf, 20, range_roll);
    _mav_put_float(buf, 24, range_fly);

    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS, buf, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_CRC);
#else
    mavlink_shapeshifter_energy_status_t packet;
    packet.time_usec = time_usec;
    packet.electrical_power = electrical_power;
    packet.energy_used = energy_used;
    packet.energy_remaining = energy_remaining;
    packet.range_roll = range_roll;
    packet.range_fly = range_fly;

    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS, (const char *)&packet, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_CRC);
#endif
}

/**
 * @brief Send a shapeshifter_energy_status message
 * @param chan MAVLink channel to send the message
 * @param struct The MAVLink struct to serialize
 */
static inline void mavlink_msg_shapeshifter_energy_status_send_struct(mavlink_channel_t chan, const mavlink_shapeshifter_energy_status_t* shapeshifter_energy_status)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    mavlink_msg_shapeshifter_energy_status_send(chan, shapeshifter_energy_status->time_usec, shapeshifter_energy_status->electrical_power, shapeshifter_energy_status->energy_used, shapeshifter_energy_status->energy_remaining, shapeshifter_energy_status->range_roll, shapeshifter_energy_status->range_fly);
#else
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS, (const char *)shapeshifter_energy_status, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_CRC);
#endif
}

#if MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN <= MAVLINK_MAX_PAYLOAD_LEN
/*
  This variant of _send() can be used to save stack space by reusing
  memory from the receive buffer.  The caller provides a
  mavlink_message_t which is the size of a full mavlink message. This
  is usually the receive buffer for the channel, and allows a reply to an
  incoming message with minimum stack space usage.
 */
static inline void mavlink_msg_shapeshifter_energy_status_send_buf(mavlink_message_t *msgbuf, mavlink_channel_t chan,  uint64_t time_usec, float electrical_power, float energy_used, float energy_remaining, float range_roll, float range_fly)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char *buf = (char *)msgbuf;
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_float(buf, 8, electrical_power);
    _mav_put_float(buf, 12, energy_used);
    _mav_put_float(buf, 16, energy_remaining);
    _mav_put_float(buf, 20, range_roll);
    _mav_put_float(buf, 24, range_fly);

    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS, buf, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_CRC);
#else
    mavlink_shapeshifter_energy_status_t *packet = (mavlink_shapeshifter_energy_status_t *)msgbuf;
    packet->time_usec = time_usec;
    packet->electrical_power = electrical_power;
    packet->energy_used = energy_used;
    packet->energy_remaining = energy_remaining;
    packet->range_roll = range_roll;
    packet->range_fly = range_fly;

    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS, (const char *)packet, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_CRC);
#endif
}
#endif

#endif

// MESSAGE SHAPESHIFTER_ENERGY_STATUS UNPACKING


/**
 * @brief Get field time_usec from shapeshifter_energy_status message
 *
 * @return [us] Timestamp (time since system boot).
 */
static inline uint64_t mavlink_msg_shapeshifter_energy_status_get_time_usec(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint64_t(msg,  0);
}

/**
 * @brief Get field electrical_power from shapeshifter_energy_status message
 *
 * @return [W] Electrical power drawn by the rotors now.
 */
static inline float mavlink_msg_shapeshifter_energy_status_get_electrical_power(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  8);
}

/**
 * @brief Get field energy_used from shapeshifter_energy_status message
 *
 * @return [hJ] Energy drawn since boot [hJ = 100 J].
 */
static inline float mavlink_msg_shapeshifter_energy_status_get_energy_used(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  12);
}

/**
 * @brief Get field energy_remaining from shapeshifter_energy_status message
 *
 * @return [hJ] Energy left in the battery [hJ = 100 J].
 */
static inline float mavlink_msg_shapeshifter_energy_status_get_energy_remaining(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  16);
}

/**
 * @brief Get field range_roll from shapeshifter_energy_status message
 *
 * @return [m] Estimated range left rolling at the optimal speed (NaN if unknown).
 */
static inline float mavlink_msg_shapeshifter_energy_status_get_range_roll(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  20);
}

/**
 * @brief Get field range_fly from shapeshifter_energy_status message
 *
 * @return [m] Estimated range left flying at the optimal speed (NaN if unknown).
 */
static inline float mavlink_msg_shapeshifter_energy_status_get_range_fly(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  24);
}

/**
 * @brief Decode a shapeshifter_energy_status message into a struct
 *
 * @param msg The message to decode
 * @param shapeshifter_energy_status C-struct to decode the message contents into
 */
static inline void mavlink_msg_shapeshifter_energy_status_decode(const mavlink_message_t* msg, mavlink_shapeshifter_energy_status_t* shapeshifter_energy_status)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    shapeshifter_energy_status->time_usec = mavlink_msg_shapeshifter_energy_status_get_time_usec(msg);
    shapeshifter_energy_status->electrical_power = mavlink_msg_shapeshifter_energy_status_get_electrical_power(msg);
    shapeshifter_energy_status->energy_used = mavlink_msg_shapeshifter_energy_status_get_energy_used(msg);
    shapeshifter_energy_status->energy_remaining = mavlink_msg_shapeshifter_energy_status_get_energy_remaining(msg);
    shapeshifter_energy_status->range_roll = mavlink_msg_shapeshifter_energy_status_get_range_roll(msg);
    shapeshifter_energy_status->range_fly = mavlink_msg_shapeshifter_energy_status_get_range_fly(msg);
#else
        uint8_t len = msg->len < MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN? msg->len : MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN;
        memset(shapeshifter_energy_status, 0, MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS_LEN);
    memcpy(shapeshifter_energy_status, _MAV_PAYLOAD(msg), len);
#endif
}
