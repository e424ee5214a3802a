#pragma once
// MESSAGE SHAPESHIFTER_GROUND_ESTIMATE PACKING

#include <stdint.h>

#define MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE 54105


typedef struct __mavlink_shapeshifter_ground_estimate_t {
 uint64_t time_usec; /*< [us] Timestamp (the leading Cobot's time since boot) of the sample that completed the estimate.*/
 float north; /*< [m] Mean north position of the window in the leading Cobot's local frame.*/
 float east; /*< [m] Mean east position of the window in the leading Cobot's local frame.*/
 float crr; /*<  Rolling-resistance coefficient C_rr (dimensionless).*/
 float crr_sigma; /*<  One standard deviation of crr (dimensionless).*/
 float slope; /*< [rad] Slope along the direction of travel, positive uphill.*/
 float distance; /*< [m] Distance of steady rolling the estimate spans.*/
 uint16_t samples; /*<  IMU samples in the estimate (saturates at 65535).*/
} mavlink_shapeshifter_ground_estimate_t;

#define MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN 34
#define MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_MIN_LEN 34
#define MAVLINK_MSG_ID_54105_LEN 34
#define MAVLINK_MSG_ID_54105_MIN_LEN 34

#define MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_CRC 163
#define MAVLINK_MSG_ID_54105_CRC 163



#if MAVLINK_COMMAND_24BIT
#define MAVLINK_MESSAGE_INFO_SHAPESHIFTER_GROUND_ESTIMATE { \
    54105, \
    "SHAPESHIFTER_GROUND_ESTIMATE", \
    8, \
    {  { "time_usec", NULL, MAVLINK_TYPE_UINT64_T, 0, 0, offsetof(mavlink_shapeshifter_ground_estimate_t, time_usec) }, \
         { "north", NULL, MAVLINK_TYPE_FLOAT, 0, 8, offsetof(mavlink_shapeshifter_ground_estimate_t, north) }, \
         { "east", NULL, MAVLINK_TYPE_FLOAT, 0, 12, offsetof(mavlink_shapeshifter_ground_estimate_t, east) }, \
         { "crr", NULL, MAVLINK_TYPE_FLOAT, 0, 16, offsetof(mavlink_shapeshifter_ground_estimate_t, crr) }, \
         { "crr_sigma", NULL, MAVLINK_TYPE_FLOAT, 0, 20, offsetof(mavlink_shapeshifter_ground_estimate_t, crr_sigma) }, \
         { "slope", NULL, MAVLINK_TYPE_FLOAT, 0, 24, offsetof(mavlink_shapeshifter_ground_estimate_t, slope) }, \
         { "distance", NULL, MAVLINK_TYPE_FLOAT, 0, 28, offsetof(mavlink_shapeshifter_ground_estimate_t, distance) }, \
         { "samples", NULL, MAVLINK_TYPE_UINT16_T, 0, 32, offsetof(mavlink_shapeshifter_ground_estimate_t, samples) }, \
         } \
}
#else
#define MAVLINK_MESSAGE_INFO_SHAPESHIFTER_GROUND_ESTIMATE { \
    "SHAPESHIFTER_GROUND_ESTIMATE", \
    8, \
    {  { "time_usec", NULL, MAVLINK_TYPE_UINT64_T, 0, 0, offsetof(mavlink_shapeshifter_ground_estimate_t, time_usec) }, \
         { "north", NULL, MAVLINK_TYPE_FLOAT, 0, 8, offsetof(mavlink_shapeshifter_ground_estimate_t, north) }, \
         { "east", NULL, MAVLINK_TYPE_FLOAT, 0, 12, offsetof(mavlink_shapeshifter_ground_estimate_t, east) }, \
         { "crr", NULL, MAVLINK_TYPE_FLOAT, 0, 16, offsetof(mavlink_shapeshifter_ground_estimate_t, crr) }, \
         { "crr_sigma", NULL, MAVLINK_TYPE_FLOAT, 0, 20, offsetof(mavlink_shapeshifter_ground_estimate_t, crr_sigma) }, \
         { "slope", NULL, MAVLINK_TYPE_FLOAT, 0, 24, offsetof(mavlink_shapeshifter_ground_estimate_t, slope) }, \
         { "distance", NULL, MAVLINK_TYPE_FLOAT, 0, 28, offsetof(mavlink_shapeshifter_ground_estimate_t, distance) }, \
         { "samples", NULL, MAVLINK_TYPE_UINT16_T, 0, 32, offsetof(mavlink_shapeshifter_ground_estimate_t, samples) }, \
         } \
}
#endif

/**
 * @brief Pack a shapeshifter_ground_estimate message
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param msg The MAVLink message to compress the data into
 *
 * @param time_usec [us] Timestamp (the leading Cobot's time since boot) of the sample that completed the estimate.
 * @param north [m] Mean north position of the window in the leading Cobot's local frame.
 * @param east [m] Mean east position of the window in the leading Cobot's local frame.
 * @param crr  Rolling-resistance coefficient C_rr (dimensionless).
 * @param crr_sigma  One standard deviation of crr (dimensionless).
 * @param slope [rad] Slope along the direction of travel, positive uphill.
 * @param distance [m] Distance of steady rolling the estimate spans.
 * @param samples  IMU samples in the estimate (saturates at 65535).
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_ground_estimate_pack(uint8_t system_id, uint8_t component_id, mavlink_message_t* msg,
                               uint64_t time_usec, float north, float east, float crr, float crr_sigma, float slope, float distance, uint16_t samples)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_float(buf, 8, north);
    _mav_put_float(buf, 12, east);
    _mav_put_float(buf, 16, crr);
    _mav_put_float(buf, 20, crr_sigma);
    _mav_put_float(buf, 24, slope);
    _mav_put_float(buf, 28, distance);
    _mav_put_uint16_t(buf, 32, samples);

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN);
#else
    mavlink_shapeshifter_ground_estimate_t packet;
    packet.time_usec = time_usec;
    packet.north = north;
    packet.east = east;
    packet.crr = crr;
    packet.crr_sigma = crr_sigma;
    packet.slope = slope;
    packet.distance = distance;
    packet.samples = samples;

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE;
    return mavlink_finalize_message(msg, system_id, component_id, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_CRC);
}

/**
 * @brief Pack a shapeshifter_ground_estimate message
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param status MAVLink status structure
 * @param msg The MAVLink message to compress the data into
 *
 * @param time_usec [us] Timestamp (the leading Cobot's time since boot) of the sample that completed the estimate.
 * @param north [m] Mean north position of the window in the leading Cobot's local frame.
 * @param east [m] Mean east position of the window in the leading Cobot's local frame.
 * @param crr  Rolling-resistance coefficient C_rr (dimensionless).
 * @param crr_sigma  One standard deviation of crr (dimensionless).
 * @param slope [rad] Slope along the direction of travel, positive uphill.
 * @param distance [m] Distance of steady rolling the estimate spans.
 * @param samples  IMU samples in the estimate (saturates at 65535).
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_ground_estimate_pack_status(uint8_t system_id, uint8_t component_id, mavlink_status_t *_status, mavlink_message_t* msg,
                               uint64_t time_usec, float north, float east, float crr, float crr_sigma, float slope, float distance, uint16_t samples)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_float(buf, 8, north);
    _mav_put_float(buf, 12, east);
    _mav_put_float(buf, 16, crr);
    _mav_put_float(buf, 20, crr_sigma);
    _mav_put_float(buf, 24, slope);
    _mav_put_float(buf, 28, distance);
    _mav_put_uint16_t(buf, 32, samples);

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN);
#else
    mavlink_shapeshifter_ground_estimate_t packet;
    packet.time_usec = time_usec;
    packet.north = north;
    packet.east = east;
    packet.crr = crr;
    packet.crr_sigma = crr_sigma;
    packet.slope = slope;
    packet.distance = distance;
    packet.samples = samples;

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE;
#if MAVLINK_CRC_EXTRA
    return mavlink_finalize_message_buffer(msg, system_id, component_id, _status, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_CRC);
#else
    return mavlink_finalize_message_buffer(msg, system_id, component_id, _status, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN);
#endif
}

/**
 * @brief Pack a shapeshifter_ground_estimate message on a channel
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param chan The MAVLink channel this message will be sent over
 * @param msg The MAVLink message to compress the data into
 * @param time_usec [us] Timestamp (the leading Cobot's time since boot) of the sample that completed the estimate.
 * @param north [m] Mean north position of the window in the leading Cobot's local frame.
 * @param east [m] Mean east position of the window in the leading Cobot's local frame.
 * @param crr  Rolling-resistance coefficient C_rr (dimensionless).
 * @param crr_sigma  One standard deviation of crr (dimensionless).
 * @param slope [rad] Slope along the direction of travel, positive uphill.
 * @param distance [m] Distance of steady rolling the estimate spans.
 * @param samples  IMU samples in the estimate (saturates at 65535).
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_ground_estimate_pack_chan(uint8_t system_id, uint8_t component_id, uint8_t chan,
                               mavlink_message_t* msg,
                                   uint64_t time_usec,float north,float east,float crr,float crr_sigma,float slope,float distance,uint16_t samples)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_float(buf, 8, north);
    _mav_put_float(buf, 12, east);
    _mav_put_float(buf, 16, crr);
    _mav_put_float(buf, 20, crr_sigma);
    _mav_put_float(buf, 24, slope);
    _mav_put_float(buf, 28, distance);
    _mav_put_uint16_t(buf, 32, samples);

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN);
#else
    mavlink_shapeshifter_ground_estimate_t packet;
    packet.time_usec = time_usec;
    packet.north = north;
    packet.east = east;
    packet.crr = crr;
    packet.crr_sigma = crr_sigma;
    packet.slope = slope;
    packet.distance = distance;
    packet.samples = samples;

        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE;
    return mavlink_finalize_message_chan(msg, system_id, component_id, chan, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_CRC);
}

/**
 * @brief Encode a shapeshifter_ground_estimate struct
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_ground_estimate C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_ground_estimate_encode(uint8_t system_id, uint8_t component_id, mavlink_message_t* msg, const mavlink_shapeshifter_ground_estimate_t* shapeshifter_ground_estimate)
{
    return mavlink_msg_shapeshifter_ground_estimate_pack(system_id, component_id, msg, shapeshifter_ground_estimate->time_usec, shapeshifter_ground_estimate->north, shapeshifter_ground_estimate->east, shapeshifter_ground_estimate->crr, shapeshifter_ground_estimate->crr_sigma, shapeshifter_ground_estimate->slope, shapeshifter_ground_estimate->distance, shapeshifter_ground_estimate->samples);
}

/**
 * @brief Encode a shapeshifter_ground_estimate struct on a channel
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param chan The MAVLink channel this message will be sent over
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_ground_estimate C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_ground_estimate_encode_chan(uint8_t system_id, uint8_t component_id, uint8_t chan, mavlink_message_t* msg, const mavlink_shapeshifter_ground_estimate_t* shapeshifter_ground_estimate)
{
    return mavlink_msg_shapeshifter_ground_estimate_pack_chan(system_id, component_id, chan, msg, shapeshifter_ground_estimate->time_usec, shapeshifter_ground_estimate->north, shapeshifter_ground_estimate->east, shapeshifter_ground_estimate->crr, shapeshifter_ground_estimate->crr_sigma, shapeshifter_ground_estimate->slope, shapeshifter_ground_estimate->distance, shapeshifter_ground_estimate->samples);
}

/**
 * @brief Encode a shapeshifter_ground_estimate struct with provided status structure
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param status MAVLink status structure
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_ground_estimate C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_ground_estimate_encode_status(uint8_t system_id, uint8_t component_id, mavlink_status_t* _status, mavlink_message_t* msg, const mavlink_shapeshifter_ground_estimate_t* shapeshifter_ground_estimate)
{
    return mavlink_msg_shapeshifter_ground_estimate_pack_status(system_id, component_id, _status, msg,  shapeshifter_ground_estimate->time_usec, shapeshifter_ground_estimate->north, shapeshifter_ground_estimate->east, shapeshifter_ground_estimate->crr, shapeshifter_ground_estimate->crr_sigma, shapeshifter_ground_estimate->slope, shapeshifter_ground_estimate->distance, shapeshifter_ground_estimate->samples);
}

/**
 * @brief Send a shapeshifter_ground_estimate message
 * @param chan MAVLink channel to send the message
 *
 * @param time_usec [us] Timestamp (the leading Cobot's time since boot) of the sample that completed the estimate.
 * @param north [m] Mean north position of the window in the leading Cobot's local frame.
 * @param east [m] Mean east position of the window in the leading Cobot's local frame.
 * @param crr  Rolling-resistance coefficient C_rr (dimensionless).
 * @param crr_sigma  One standard deviation of crr (dimensionless).
 * @param slope [rad] Slope along the direction of travel, positive uphill.
 * @param distance [m] Distance of steady rolling the estimate spans.
 * @param samples  IMU samples in the estimate (saturates at 65535).
 */
#ifdef MAVLINK_USE_CONVENIENCE_FUNCTIONS

static inline void mavlink_msg_shapeshifter_ground_estimate_send(mavlink_channel_t chan, uint64_t time_usec, float north, float east, float crr, float crr_sigma, float slope, float distance, uint16_t samples)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_float(buf, 8, north);
    _mav_put_float(buf, 12, east);
    _mav_put_float(buf, 16, crr);
    _mav_put_float(buf, 20, crr_sigma);
    _mav_put_float(buf, 24, slope);
    _mav_put_float(buf, 28, distance);
    _mav_put_uint16_t(buf, 32, samples);

    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE, buf, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_CRC);
#else
    mavlink_shapeshifter_ground_estimate_t packet;
    packet.time_usec = time_usec;
    packet.north = north;
    packet.east = east;
    packet.crr = crr;
    packet.crr_sigma = crr_sigma;
    packet.slope = slope;
    packet.distance = distance;
    packet.samples = samples;

    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE, (const char *)&packet, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_CRC);
#endif
}

/**
 * @brief Send a shapeshifter_ground_estimate message
 * @param chan MAVLink channel to send the message
 * @param struct The MAVLink struct to serialize
 */
static inline void mavlink_msg_shapeshifter_ground_estimate_send_struct(mavlink_channel_t chan, const mavlink_shapeshifter_ground_estimate_t* shapeshifter_ground_estimate)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    mavlink_msg_shapeshifter_ground_estimate_send(chan, shapeshifter_ground_estimate->time_usec, shapeshifter_ground_estimate->north, shapeshifter_ground_estimate->east, shapeshifter_ground_estimate->crr, shapeshifter_ground_estimate->crr_sigma, shapeshifter_ground_estimate->slope, shapeshifter_ground_estimate->distance, shapeshifter_ground_estimate->samples);
#else
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE, (const char *)shapeshifter_ground_estimate, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_CRC);
#endif
}

#if MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN <= MAVLINK_MAX_PAYLOAD_LEN
/*
  This variant of _send() can be used to save stack space by reusing
  memory from the receive buffer.  The caller provides a
  mavlink_message_t which is the size of a full mavlink message. This
  is usually the receive buffer for the channel, and allows a reply to an
  incoming message with minimum stack space usage.
 */
static inline void mavlink_msg_shapeshifter_ground_estimate_send_buf(mavlink_message_t *msgbuf, mavlink_channel_t chan,  uint64_t time_usec, float north, float east, float crr, float crr_sigma, float slope, float distance, uint16_t samples)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char *buf = (char *)msgbuf;
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_float(buf, 8, north);
    _mav_put_float(buf, 12, east);
    _mav_put_float(buf, 16, crr);
    _mav_put_float(buf, 20, crr_sigma);
    _mav_put_float(buf, 24, slope);
    _mav_put_float(buf, 28, distance);
    _mav_put_uint16_t(buf, 32, samples);

    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE, buf, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_CRC);
#else
    mavlink_shapeshifter_ground_estimate_t *packet = (mavlink_shapeshifter_ground_estimate_t *)msgbuf;
    packet->time_usec = time_usec;
    packet->north = north;
    packet->east = east;
    packet->crr = crr;
    packet->crr_sigma = crr_sigma;
    packet->slope = slope;
    packet->distance = distance;
    packet->samples = samples;

    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE, (const char *)packet, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_CRC);
#endif
}
#endif

#endif

// MESSAGE SHAPESHIFTER_GROUND_ESTIMATE UNPACKING


/**
 * @brief Get field time_usec from shapeshifter_ground_estimate message
 *
 * @return [us] Timestamp (the leading Cobot's time since boot) of the sample that completed the estimate.
 */
static inline uint64_t mavlink_msg_shapeshifter_ground_estimate_get_time_usec(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint64_t(msg,  0);
}

/**
 * @brief Get field north from shapeshifter_ground_estimate message
 *
 * @return [m] Mean north position of the window in the leading Cobot's local frame.
 */
static inline float mavlink_msg_shapeshifter_ground_estimate_get_north(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  8);
}

/**
 * @brief Get field east from shapeshifter_ground_estimate message
 *
 * @return [m] Mean east position of the window in the leading Cobot's local frame.
 */
static inline float mavlink_msg_shapeshifter_ground_estimate_get_east(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  12);
}

/**
 * @brief Get field crr from shapeshifter_ground_estimate message
 *
 * @return  Rolling-resistance coefficient C_rr (dimensionless).
 */
static inline float mavlink_msg_shapeshifter_ground_estimate_get_crr(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  16);
}

/**
 * @brief Get field crr_sigma from shapeshifter_ground_estimate message
 *
 * @return  One standard deviation of crr (dimensionless).
 */
static inline float mavlink_msg_shapeshifter_ground_estimate_get_crr_sigma(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  20);
}

/**
 * @brief Get field slope from shapeshifter_ground_estimate message
 *
 * @return [rad] Slope along the direction of travel, positive uphill.
 */
static inline float mavlink_msg_shapeshifter_ground_estimate_get_slope(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  24);
}

/**
 * @brief Get field distance from shapeshifter_ground_estimate message
 *
 * @return [m] Distance of steady rolling the estimate spans.
 */
static inline float mavlink_msg_shapeshifter_ground_estimate_get_distance(const mavlink_message_t* msg)
{
    return _MAV_RETURN_float(msg,  28);
}

/**
 * @brief Get field samples from shapeshifter_ground_estimate message
 *
 * @return  IMU samples in the estimate (saturates at 65535).
 */
static inline uint16_t mavlink_msg_shapeshifter_ground_estimate_get_samples(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint16_t(msg,  32);
}

/**
 * @brief Decode a shapeshifter_ground_estimate message into a struct
 *
 * @param msg The message to decode
 * @param shapeshifter_ground_estimate C-struct to decode the message contents into
 */
static inline void mavlink_msg_shapeshifter_ground_estimate_decode(const mavlink_message_t* msg, mavlink_shapeshifter_ground_estimate_t* shapeshifter_ground_estimate)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    shapeshifter_ground_estimate->time_usec = mavlink_msg_shapeshifter_ground_estimate_get_time_usec(msg);
    shapeshifter_ground_estimate->north = mavlink_msg_shapeshifter_ground_estimate_get_north(msg);
    shapeshifter_ground_estimate->east = mavlink_msg_shapeshifter_ground_estimate_get_east(msg);
    shapeshifter_ground_estimate->crr = mavlink_msg_shapeshifter_ground_estimate_get_crr(msg);
    shapeshifter_ground_estimate->crr_sigma = mavlink_msg_shapeshifter_ground_estimate_get_crr_sigma(msg);
    shapeshifter_ground_estimate->slope = mavlink_msg_shapeshifter_ground_estimate_get_slope(msg);
    shapeshifter_ground_estimate->distance = mavlink_msg_shapeshifter_ground_estimate_get_distance(msg);
    shapeshifter_ground_estimate->samples = mavlink_msg_shapeshifter_ground_estimate_get_samples(msg);
#else
        uint8_t len = msg->len < MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN? msg->len : MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN;
        memset(shapeshifter_ground_estimate, 0, MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE_LEN);
    memcpy(shapeshifter_ground_estimate, _MAV_PAYLOAD(msg), len);
#endif
}
