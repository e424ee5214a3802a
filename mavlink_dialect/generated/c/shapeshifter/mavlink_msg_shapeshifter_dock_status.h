#pragma once
// MESSAGE SHAPESHIFTER_DOCK_STATUS PACKING

#include <stdint.h>

#define MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS 54100


typedef struct __mavlink_shapeshifter_dock_status_t {
 uint64_t time_usec; /*< [us] Timestamp (time since system boot).*/
 float holding_force_n[2]; /*<  Present magnetic holding force of each side [N] (0 when released or without contact).*/
 uint8_t pem_state[2]; /*<  PEM state of each docking side.*/
 uint8_t contact[2]; /*<  1 where the side touches its partner's plate, else 0.*/
 uint8_t partner_sysid; /*<  System id of the docked partner, 0 if none.*/
 uint8_t docked; /*<  1 when both sides hold the partner (latched), else 0.*/
 uint8_t dock_pose; /*<  1 when the Cobot lies in docking pose (shell down), else 0.*/
} mavlink_shapeshifter_dock_status_t;

#define MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN 23
#define MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_MIN_LEN 23
#define MAVLINK_MSG_ID_54100_LEN 23
#define MAVLINK_MSG_ID_54100_MIN_LEN 23

#define MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_CRC 121
#define MAVLINK_MSG_ID_54100_CRC 121

#define MAVLINK_MSG_SHAPESHIFTER_DOCK_STATUS_FIELD_HOLDING_FORCE_N_LEN 2
#define MAVLINK_MSG_SHAPESHIFTER_DOCK_STATUS_FIELD_PEM_STATE_LEN 2
#define MAVLINK_MSG_SHAPESHIFTER_DOCK_STATUS_FIELD_CONTACT_LEN 2

#if MAVLINK_COMMAND_24BIT
#define MAVLINK_MESSAGE_INFO_SHAPESHIFTER_DOCK_STATUS { \
    54100, \
    "SHAPESHIFTER_DOCK_STATUS", \
    7, \
    {  { "time_usec", NULL, MAVLINK_TYPE_UINT64_T, 0, 0, offsetof(mavlink_shapeshifter_dock_status_t, time_usec) }, \
         { "pem_state", NULL, MAVLINK_TYPE_UINT8_T, 2, 16, offsetof(mavlink_shapeshifter_dock_status_t, pem_state) }, \
         { "contact", NULL, MAVLINK_TYPE_UINT8_T, 2, 18, offsetof(mavlink_shapeshifter_dock_status_t, contact) }, \
         { "holding_force_n", NULL, MAVLINK_TYPE_FLOAT, 2, 8, offsetof(mavlink_shapeshifter_dock_status_t, holding_force_n) }, \
         { "partner_sysid", NULL, MAVLINK_TYPE_UINT8_T, 0, 20, offsetof(mavlink_shapeshifter_dock_status_t, partner_sysid) }, \
         { "docked", NULL, MAVLINK_TYPE_UINT8_T, 0, 21, offsetof(mavlink_shapeshifter_dock_status_t, docked) }, \
         { "dock_pose", NULL, MAVLINK_TYPE_UINT8_T, 0, 22, offsetof(mavlink_shapeshifter_dock_status_t, dock_pose) }, \
         } \
}
#else
#define MAVLINK_MESSAGE_INFO_SHAPESHIFTER_DOCK_STATUS { \
    "SHAPESHIFTER_DOCK_STATUS", \
    7, \
    {  { "time_usec", NULL, MAVLINK_TYPE_UINT64_T, 0, 0, offsetof(mavlink_shapeshifter_dock_status_t, time_usec) }, \
         { "pem_state", NULL, MAVLINK_TYPE_UINT8_T, 2, 16, offsetof(mavlink_shapeshifter_dock_status_t, pem_state) }, \
         { "contact", NULL, MAVLINK_TYPE_UINT8_T, 2, 18, offsetof(mavlink_shapeshifter_dock_status_t, contact) }, \
         { "holding_force_n", NULL, MAVLINK_TYPE_FLOAT, 2, 8, offsetof(mavlink_shapeshifter_dock_status_t, holding_force_n) }, \
         { "partner_sysid", NULL, MAVLINK_TYPE_UINT8_T, 0, 20, offsetof(mavlink_shapeshifter_dock_status_t, partner_sysid) }, \
         { "docked", NULL, MAVLINK_TYPE_UINT8_T, 0, 21, offsetof(mavlink_shapeshifter_dock_status_t, docked) }, \
         { "dock_pose", NULL, MAVLINK_TYPE_UINT8_T, 0, 22, offsetof(mavlink_shapeshifter_dock_status_t, dock_pose) }, \
         } \
}
#endif

/**
 * @brief Pack a shapeshifter_dock_status message
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param msg The MAVLink message to compress the data into
 *
 * @param time_usec [us] Timestamp (time since system boot).
 * @param pem_state  PEM state of each docking side.
 * @param contact  1 where the side touches its partner's plate, else 0.
 * @param holding_force_n  Present magnetic holding force of each side [N] (0 when released or without contact).
 * @param partner_sysid  System id of the docked partner, 0 if none.
 * @param docked  1 when both sides hold the partner (latched), else 0.
 * @param dock_pose  1 when the Cobot lies in docking pose (shell down), else 0.
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_dock_status_pack(uint8_t system_id, uint8_t component_id, mavlink_message_t* msg,
                               uint64_t time_usec, const uint8_t *pem_state, const uint8_t *contact, const float *holding_force_n, uint8_t partner_sysid, uint8_t docked, uint8_t dock_pose)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_uint8_t(buf, 20, partner_sysid);
    _mav_put_uint8_t(buf, 21, docked);
    _mav_put_uint8_t(buf, 22, dock_pose);
    _mav_put_float_array(buf, 8, holding_force_n, 2);
    _mav_put_uint8_t_array(buf, 16, pem_state, 2);
    _mav_put_uint8_t_array(buf, 18, contact, 2);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN);
#else
    mavlink_shapeshifter_dock_status_t packet;
    packet.time_usec = time_usec;
    packet.partner_sysid = partner_sysid;
    packet.docked = docked;
    packet.dock_pose = dock_pose;
    mav_array_memcpy(packet.holding_force_n, holding_force_n, sizeof(float)*2);
    mav_array_memcpy(packet.pem_state, pem_state, sizeof(uint8_t)*2);
    mav_array_memcpy(packet.contact, contact, sizeof(uint8_t)*2);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS;
    return mavlink_finalize_message(msg, system_id, component_id, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_CRC);
}

/**
 * @brief Pack a shapeshifter_dock_status message
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param status MAVLink status structure
 * @param msg The MAVLink message to compress the data into
 *
 * @param time_usec [us] Timestamp (time since system boot).
 * @param pem_state  PEM state of each docking side.
 * @param contact  1 where the side touches its partner's plate, else 0.
 * @param holding_force_n  Present magnetic holding force of each side [N] (0 when released or without contact).
 * @param partner_sysid  System id of the docked partner, 0 if none.
 * @param docked  1 when both sides hold the partner (latched), else 0.
 * @param dock_pose  1 when the Cobot lies in docking pose (shell down), else 0.
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_dock_status_pack_status(uint8_t system_id, uint8_t component_id, mavlink_status_t *_status, mavlink_message_t* msg,
                               uint64_t time_usec, const uint8_t *pem_state, const uint8_t *contact, const float *holding_force_n, uint8_t partner_sysid, uint8_t docked, uint8_t dock_pose)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_uint8_t(buf, 20, partner_sysid);
    _mav_put_uint8_t(buf, 21, docked);
    _mav_put_uint8_t(buf, 22, dock_pose);
    _mav_put_float_array(buf, 8, holding_force_n, 2);
    _mav_put_uint8_t_array(buf, 16, pem_state, 2);
    _mav_put_uint8_t_array(buf, 18, contact, 2);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN);
#else
    mavlink_shapeshifter_dock_status_t packet;
    packet.time_usec = time_usec;
    packet.partner_sysid = partner_sysid;
    packet.docked = docked;
    packet.dock_pose = dock_pose;
    mav_array_memcpy(packet.holding_force_n, holding_force_n, sizeof(float)*2);
    mav_array_memcpy(packet.pem_state, pem_state, sizeof(uint8_t)*2);
    mav_array_memcpy(packet.contact, contact, sizeof(uint8_t)*2);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS;
#if MAVLINK_CRC_EXTRA
    return mavlink_finalize_message_buffer(msg, system_id, component_id, _status, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_CRC);
#else
    return mavlink_finalize_message_buffer(msg, system_id, component_id, _status, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN);
#endif
}

/**
 * @brief Pack a shapeshifter_dock_status message on a channel
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param chan The MAVLink channel this message will be sent over
 * @param msg The MAVLink message to compress the data into
 * @param time_usec [us] Timestamp (time since system boot).
 * @param pem_state  PEM state of each docking side.
 * @param contact  1 where the side touches its partner's plate, else 0.
 * @param holding_force_n  Present magnetic holding force of each side [N] (0 when released or without contact).
 * @param partner_sysid  System id of the docked partner, 0 if none.
 * @param docked  1 when both sides hold the partner (latched), else 0.
 * @param dock_pose  1 when the Cobot lies in docking pose (shell down), else 0.
 * @return length of the message in bytes (excluding serial stream start sign)
 */
static inline uint16_t mavlink_msg_shapeshifter_dock_status_pack_chan(uint8_t system_id, uint8_t component_id, uint8_t chan,
                               mavlink_message_t* msg,
                                   uint64_t time_usec,const uint8_t *pem_state,const uint8_t *contact,const float *holding_force_n,uint8_t partner_sysid,uint8_t docked,uint8_t dock_pose)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_uint8_t(buf, 20, partner_sysid);
    _mav_put_uint8_t(buf, 21, docked);
    _mav_put_uint8_t(buf, 22, dock_pose);
    _mav_put_float_array(buf, 8, holding_force_n, 2);
    _mav_put_uint8_t_array(buf, 16, pem_state, 2);
    _mav_put_uint8_t_array(buf, 18, contact, 2);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), buf, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN);
#else
    mavlink_shapeshifter_dock_status_t packet;
    packet.time_usec = time_usec;
    packet.partner_sysid = partner_sysid;
    packet.docked = docked;
    packet.dock_pose = dock_pose;
    mav_array_memcpy(packet.holding_force_n, holding_force_n, sizeof(float)*2);
    mav_array_memcpy(packet.pem_state, pem_state, sizeof(uint8_t)*2);
    mav_array_memcpy(packet.contact, contact, sizeof(uint8_t)*2);
        memcpy(_MAV_PAYLOAD_NON_CONST(msg), &packet, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN);
#endif

    msg->msgid = MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS;
    return mavlink_finalize_message_chan(msg, system_id, component_id, chan, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_CRC);
}

/**
 * @brief Encode a shapeshifter_dock_status struct
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_dock_status C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_dock_status_encode(uint8_t system_id, uint8_t component_id, mavlink_message_t* msg, const mavlink_shapeshifter_dock_status_t* shapeshifter_dock_status)
{
    return mavlink_msg_shapeshifter_dock_status_pack(system_id, component_id, msg, shapeshifter_dock_status->time_usec, shapeshifter_dock_status->pem_state, shapeshifter_dock_status->contact, shapeshifter_dock_status->holding_force_n, shapeshifter_dock_status->partner_sysid, shapeshifter_dock_status->docked, shapeshifter_dock_status->dock_pose);
}

/**
 * @brief Encode a shapeshifter_dock_status struct on a channel
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param chan The MAVLink channel this message will be sent over
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_dock_status C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_dock_status_encode_chan(uint8_t system_id, uint8_t component_id, uint8_t chan, mavlink_message_t* msg, const mavlink_shapeshifter_dock_status_t* shapeshifter_dock_status)
{
    return mavlink_msg_shapeshifter_dock_status_pack_chan(system_id, component_id, chan, msg, shapeshifter_dock_status->time_usec, shapeshifter_dock_status->pem_state, shapeshifter_dock_status->contact, shapeshifter_dock_status->holding_force_n, shapeshifter_dock_status->partner_sysid, shapeshifter_dock_status->docked, shapeshifter_dock_status->dock_pose);
}

/**
 * @brief Encode a shapeshifter_dock_status struct with provided status structure
 *
 * @param system_id ID of this system
 * @param component_id ID of this component (e.g. 200 for IMU)
 * @param status MAVLink status structure
 * @param msg The MAVLink message to compress the data into
 * @param shapeshifter_dock_status C-struct to read the message contents from
 */
static inline uint16_t mavlink_msg_shapeshifter_dock_status_encode_status(uint8_t system_id, uint8_t component_id, mavlink_status_t* _status, mavlink_message_t* msg, const mavlink_shapeshifter_dock_status_t* shapeshifter_dock_status)
{
    return mavlink_msg_shapeshifter_dock_status_pack_status(system_id, component_id, _status, msg,  shapeshifter_dock_status->time_usec, shapeshifter_dock_status->pem_state, shapeshifter_dock_status->contact, shapeshifter_dock_status->holding_force_n, shapeshifter_dock_status->partner_sysid, shapeshifter_dock_status->docked, shapeshifter_dock_status->dock_pose);
}

/**
 * @brief Send a shapeshifter_dock_status message
 * @param chan MAVLink channel to send the message
 *
 * @param time_usec [us] Timestamp (time since system boot).
 * @param pem_state  PEM state of each docking side.
 * @param contact  1 where the side touches its partner's plate, else 0.
 * @param holding_force_n  Present magnetic holding force of each side [N] (0 when released or without contact).
 * @param partner_sysid  System id of the docked partner, 0 if none.
 * @param docked  1 when both sides hold the partner (latched), else 0.
 * @param dock_pose  1 when the Cobot lies in docking pose (shell down), else 0.
 */
#ifdef MAVLINK_USE_CONVENIENCE_FUNCTIONS

static inline void mavlink_msg_shapeshifter_dock_status_send(mavlink_channel_t chan, uint64_t time_usec, const uint8_t *pem_state, const uint8_t *contact, const float *holding_force_n, uint8_t partner_sysid, uint8_t docked, uint8_t dock_pose)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char buf[MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN];
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_uint8_t(buf, 20, partner_sysid);
    _mav_put_uint8_t(buf, 21, docked);
    _mav_put_uint8_t(buf, 22, dock_pose);
    _mav_put_float_array(buf, 8, holding_force_n, 2);
    _mav_put_uint8_t_array(buf, 16, pem_state, 2);
    _mav_put_uint8_t_array(buf, 18, contact, 2);
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS, buf, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_CRC);
#else
    mavlink_shapeshifter_dock_status_t packet;
    packet.time_usec = time_usec;
    packet.partner_sysid = partner_sysid;
    packet.docked = docked;
    packet.dock_pose = dock_pose;
    mav_array_memcpy(packet.holding_force_n, holding_force_n, sizeof(float)*2);
    mav_array_memcpy(packet.pem_state, pem_state, sizeof(uint8_t)*2);
    mav_array_memcpy(packet.contact, contact, sizeof(uint8_t)*2);
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS, (const char *)&packet, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_CRC);
#endif
}

/**
 * @brief Send a shapeshifter_dock_status message
 * @param chan MAVLink channel to send the message
 * @param struct The MAVLink struct to serialize
 */
static inline void mavlink_msg_shapeshifter_dock_status_send_struct(mavlink_channel_t chan, const mavlink_shapeshifter_dock_status_t* shapeshifter_dock_status)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    mavlink_msg_shapeshifter_dock_status_send(chan, shapeshifter_dock_status->time_usec, shapeshifter_dock_status->pem_state, shapeshifter_dock_status->contact, shapeshifter_dock_status->holding_force_n, shapeshifter_dock_status->partner_sysid, shapeshifter_dock_status->docked, shapeshifter_dock_status->dock_pose);
#else
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS, (const char *)shapeshifter_dock_status, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_CRC);
#endif
}

#if MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN <= MAVLINK_MAX_PAYLOAD_LEN
/*
  This variant of _send() can be used to save stack space by reusing
  memory from the receive buffer.  The caller provides a
  mavlink_message_t which is the size of a full mavlink message. This
  is usually the receive buffer for the channel, and allows a reply to an
  incoming message with minimum stack space usage.
 */
static inline void mavlink_msg_shapeshifter_dock_status_send_buf(mavlink_message_t *msgbuf, mavlink_channel_t chan,  uint64_t time_usec, const uint8_t *pem_state, const uint8_t *contact, const float *holding_force_n, uint8_t partner_sysid, uint8_t docked, uint8_t dock_pose)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    char *buf = (char *)msgbuf;
    _mav_put_uint64_t(buf, 0, time_usec);
    _mav_put_uint8_t(buf, 20, partner_sysid);
    _mav_put_uint8_t(buf, 21, docked);
    _mav_put_uint8_t(buf, 22, dock_pose);
    _mav_put_float_array(buf, 8, holding_force_n, 2);
    _mav_put_uint8_t_array(buf, 16, pem_state, 2);
    _mav_put_uint8_t_array(buf, 18, contact, 2);
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS, buf, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_CRC);
#else
    mavlink_shapeshifter_dock_status_t *packet = (mavlink_shapeshifter_dock_status_t *)msgbuf;
    packet->time_usec = time_usec;
    packet->partner_sysid = partner_sysid;
    packet->docked = docked;
    packet->dock_pose = dock_pose;
    mav_array_memcpy(packet->holding_force_n, holding_force_n, sizeof(float)*2);
    mav_array_memcpy(packet->pem_state, pem_state, sizeof(uint8_t)*2);
    mav_array_memcpy(packet->contact, contact, sizeof(uint8_t)*2);
    _mav_finalize_message_chan_send(chan, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS, (const char *)packet, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_MIN_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_CRC);
#endif
}
#endif

#endif

// MESSAGE SHAPESHIFTER_DOCK_STATUS UNPACKING


/**
 * @brief Get field time_usec from shapeshifter_dock_status message
 *
 * @return [us] Timestamp (time since system boot).
 */
static inline uint64_t mavlink_msg_shapeshifter_dock_status_get_time_usec(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint64_t(msg,  0);
}

/**
 * @brief Get field pem_state from shapeshifter_dock_status message
 *
 * @return  PEM state of each docking side.
 */
static inline uint16_t mavlink_msg_shapeshifter_dock_status_get_pem_state(const mavlink_message_t* msg, uint8_t *pem_state)
{
    return _MAV_RETURN_uint8_t_array(msg, pem_state, 2,  16);
}

/**
 * @brief Get field contact from shapeshifter_dock_status message
 *
 * @return  1 where the side touches its partner's plate, else 0.
 */
static inline uint16_t mavlink_msg_shapeshifter_dock_status_get_contact(const mavlink_message_t* msg, uint8_t *contact)
{
    return _MAV_RETURN_uint8_t_array(msg, contact, 2,  18);
}

/**
 * @brief Get field holding_force_n from shapeshifter_dock_status message
 *
 * @return  Present magnetic holding force of each side [N] (0 when released or without contact).
 */
static inline uint16_t mavlink_msg_shapeshifter_dock_status_get_holding_force_n(const mavlink_message_t* msg, float *holding_force_n)
{
    return _MAV_RETURN_float_array(msg, holding_force_n, 2,  8);
}

/**
 * @brief Get field partner_sysid from shapeshifter_dock_status message
 *
 * @return  System id of the docked partner, 0 if none.
 */
static inline uint8_t mavlink_msg_shapeshifter_dock_status_get_partner_sysid(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint8_t(msg,  20);
}

/**
 * @brief Get field docked from shapeshifter_dock_status message
 *
 * @return  1 when both sides hold the partner (latched), else 0.
 */
static inline uint8_t mavlink_msg_shapeshifter_dock_status_get_docked(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint8_t(msg,  21);
}

/**
 * @brief Get field dock_pose from shapeshifter_dock_status message
 *
 * @return  1 when the Cobot lies in docking pose (shell down), else 0.
 */
static inline uint8_t mavlink_msg_shapeshifter_dock_status_get_dock_pose(const mavlink_message_t* msg)
{
    return _MAV_RETURN_uint8_t(msg,  22);
}

/**
 * @brief Decode a shapeshifter_dock_status message into a struct
 *
 * @param msg The message to decode
 * @param shapeshifter_dock_status C-struct to decode the message contents into
 */
static inline void mavlink_msg_shapeshifter_dock_status_decode(const mavlink_message_t* msg, mavlink_shapeshifter_dock_status_t* shapeshifter_dock_status)
{
#if MAVLINK_NEED_BYTE_SWAP || !MAVLINK_ALIGNED_FIELDS
    shapeshifter_dock_status->time_usec = mavlink_msg_shapeshifter_dock_status_get_time_usec(msg);
    mavlink_msg_shapeshifter_dock_status_get_holding_force_n(msg, shapeshifter_dock_status->holding_force_n);
    mavlink_msg_shapeshifter_dock_status_get_pem_state(msg, shapeshifter_dock_status->pem_state);
    mavlink_msg_shapeshifter_dock_status_get_contact(msg, shapeshifter_dock_status->contact);
    shapeshifter_dock_status->partner_sysid = mavlink_msg_shapeshifter_dock_status_get_partner_sysid(msg);
    shapeshifter_dock_status->docked = mavlink_msg_shapeshifter_dock_status_get_docked(msg);
    shapeshifter_dock_status->dock_pose = mavlink_msg_shapeshifter_dock_status_get_dock_pose(msg);
#else
        uint8_t len = msg->len < MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN? msg->len : MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN;
        memset(shapeshifter_dock_status, 0, MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS_LEN);
    memcpy(shapeshifter_dock_status, _MAV_PAYLOAD(msg), len);
#endif
}
