<?xml version="1.0"?>
<!--
  The Shapeshifter dialect: two Cobots (PX4 quadcopters) that dock magnetically into a rolling
  cylinder. Message ids 54100-54109 and command ids 46100-46109 are unused in pymavlink's all.xml
  (checked by tests/test_dialect_ids.py). Frames: NED world, FRD Cobot body, pair frame P = the
  paper's B for the docked pair (y_P is the cylinder axis), see docs/frames.md.
  Units the MAVLink schema lacks (N, J) are given in the field's name and description.
-->
<mavlink>
  <include>common.xml</include>
  <version>3</version>
  <dialect>0</dialect>
  <enums>
    <enum name="SHAPESHIFTER_CONFIG">
      <description>Configuration of the Cobot pair (the companion's state machine).</description>
      <entry value="0" name="SHAPESHIFTER_CONFIG_SINGLE_FLIGHT">
        <description>Both Cobots undocked; each flies (or sits) on its own.</description>
      </entry>
      <entry value="1" name="SHAPESHIFTER_CONFIG_DOCKING">
        <description>The base Cobot has landed propellers down; the top Cobot is descending onto it.</description>
      </entry>
      <entry value="2" name="SHAPESHIFTER_CONFIG_DOCKED">
        <description>PEMs latched: the pair is one rigid cylinder, at rest.</description>
      </entry>
      <entry value="3" name="SHAPESHIFTER_CONFIG_ROLLING">
        <description>Docked and rolling under the companion's body-rate controller.</description>
      </entry>
      <entry value="4" name="SHAPESHIFTER_CONFIG_UNDOCKING">
        <description>PEMs powered (released); the top Cobot is lifting off.</description>
      </entry>
    </enum>
    <enum name="SHAPESHIFTER_PEM_STATE">
      <description>State of one docking side's permanent electro-magnets.</description>
      <entry value="0" name="SHAPESHIFTER_PEM_RELEASED">
        <description>PEMs powered: about 0 N of holding force.</description>
      </entry>
      <entry value="1" name="SHAPESHIFTER_PEM_ENGAGED">
        <description>PEMs unpowered: they hold with their permanent field.</description>
      </entry>
    </enum>
    <enum name="SHAPESHIFTER_PEM_ACTION">
      <description>Action for MAV_CMD_SHAPESHIFTER_PEM.</description>
      <entry value="0" name="SHAPESHIFTER_PEM_ACTION_RELEASE">
        <description>Power the PEMs so that they release.</description>
      </entry>
      <entry value="1" name="SHAPESHIFTER_PEM_ACTION_ENGAGE">
        <description>Unpower the PEMs so that they hold.</description>
      </entry>
    </enum>
    <enum name="SHAPESHIFTER_MOTOR_FLAGS" bitmask="true">
      <description>Flags of SHAPESHIFTER_MOTOR_COMMAND.</description>
      <entry value="1" name="SHAPESHIFTER_MOTOR_FLAG_ZERO_TORQUE">
        <description>The sender is in a safety stop: speeds are the zero-torque command.</description>
      </entry>
    </enum>
    <enum name="MAV_CMD">
      <entry value="46100" name="MAV_CMD_SHAPESHIFTER_PEM" hasLocation="false" isDestination="false">
        <description>Engage or release this Cobot's docking PEMs.</description>
        <param index="1" label="Action" enum="SHAPESHIFTER_PEM_ACTION">Release (0) or engage (1).</param>
        <param index="2" label="Side" minValue="0" maxValue="2" increment="1">0: both sides, 1: first side, 2: second side.</param>
        <param index="3">Reserved (0)</param>
        <param index="4">Reserved (0)</param>
        <param index="5">Reserved (0)</param>
        <param index="6">Reserved (0)</param>
        <param index="7">Reserved (0)</param>
      </entry>
      <entry value="46101" name="MAV_CMD_SHAPESHIFTER_SET_CONFIGURATION" hasLocation="false" isDestination="false">
        <description>Ask the companion for a configuration transition (dock, roll, stop, undock). Refusals come back as COMMAND_ACK DENIED or TEMPORARILY_REJECTED with a STATUSTEXT reason.</description>
        <param index="1" label="Configuration" enum="SHAPESHIFTER_CONFIG">Requested configuration.</param>
        <param index="2" label="Base sysid" minValue="0" maxValue="255" increment="1">System id of the base Cobot (landed, docked onto); 0: keep the current choice.</param>
        <param index="3" label="Top sysid" minValue="0" maxValue="255" increment="1">System id of the top Cobot (flies onto the base); 0: keep the current choice.</param>
        <param index="4" label="IMU sysid" minValue="0" maxValue="255" increment="1">System id whose IMU leads the rolling controller; 0: keep.</param>
        <param index="5">Reserved (0)</param>
        <param index="6">Reserved (0)</param>
        <param index="7">Reserved (0)</param>
      </entry>
      <entry value="46102" name="MAV_CMD_SHAPESHIFTER_DOCK_PREPARE" hasLocation="false" isDestination="false">
        <description>A landed, disarmed Cobot turns onto its shell so that its propellers point to the ground and its docking face points up (param1 = 1), or back onto its feet (param1 = 0).</description>
        <param index="1" label="Pose" minValue="0" maxValue="1" increment="1">1: docking pose (shell down), 0: flight pose.</param>
        <param index="2">Reserved (0)</param>
        <param index="3">Reserved (0)</param>
        <param index="4">Reserved (0)</param>
        <param index="5">Reserved (0)</param>
        <param index="6">Reserved (0)</param>
        <param index="7">Reserved (0)</param>
      </entry>
      <entry value="46103" name="MAV_CMD_SHAPESHIFTER_ROLL_DISTANCE" hasLocation="false" isDestination="false">
        <description>Roll the docked pair a given distance along the ground at a given body rate, then stop (companion).</description>
        <param index="1" label="Distance" units="m">Distance to roll along the ground; its sign gives the direction.</param>
        <param index="2" label="Rate" units="rad/s" minValue="0">Magnitude of the body rate about y_P while rolling.</param>
        <param index="3">Reserved (0)</param>
        <param index="4">Reserved (0)</param>
        <param index="5">Reserved (0)</param>
        <param index="6">Reserved (0)</param>
        <param index="7">Reserved (0)</param>
      </entry>
    </enum>
  </enums>
  <messages>
    <message id="54100" name="SHAPESHIFTER_DOCK_STATUS">
      <description>Docking interface of one Cobot, sent by the Cobot (autopilot) at 10 Hz and on change.</description>
      <field type="uint64_t" name="time_usec" units="us">Timestamp (time since system boot).</field>
      <field type="uint8_t[2]" name="pem_state" enum="SHAPESHIFTER_PEM_STATE">PEM state of each docking side.</field>
      <field type="uint8_t[2]" name="contact">1 where the side touches its partner's plate, else 0.</field>
      <field type="float[2]" name="holding_force_n">Present magnetic holding force of each side [N] (0 when released or without contact).</field>
      <field type="uint8_t" name="partner_sysid">System id of the docked partner, 0 if none.</field>
      <field type="uint8_t" name="docked">1 when both sides hold the partner (latched), else 0.</field>
      <field type="uint8_t" name="dock_pose">1 when the Cobot lies in docking pose (shell down), else 0.</field>
    </message>
    <message id="54101" name="SHAPESHIFTER_CONFIGURATION">
      <description>The pair's configuration, sent by the companion at 2 Hz and on every transition.</description>
      <field type="uint64_t" name="time_usec" units="us">Timestamp (vehicle time of the leading Cobot).</field>
      <field type="uint8_t" name="configuration" enum="SHAPESHIFTER_CONFIG">Current configuration.</field>
      <field type="uint8_t" name="imu_sysid">System id whose IMU leads the rolling controller.</field>
      <field type="uint8_t" name="base_sysid">System id of the base Cobot (0 if not chosen).</field>
      <field type="uint8_t" name="top_sysid">System id of the top Cobot (0 if not chosen).</field>
      <field type="uint8_t" name="link_ok">Bit i set when the link to Cobot i (0-based) is healthy.</field>
      <field type="uint8_t" name="safety_stop">1 while the rolling controller holds zero torque after a fault.</field>
      <field type="float" name="rolled_distance" units="m">Distance rolled since the pair docked.</field>
      <extensions/>
      <field type="uint8_t[2]" name="cobot_sysid">System id of the Cobot on link i (0-based), 0 if none.</field>
      <field type="uint32_t[2]" name="frames_withheld">Frames from the autopilot on link i that the companion did not forward to the GCS since it started (answered in its place, as TIMESYNC, or addressed to the companion): a GCS that counts sequence gaps as lost packets subtracts them.</field>
      <field type="float" name="max_roll_rate" units="rad/s">The largest body rate the companion accepts for the rolling pair (ROLL_SETPOINT and ROLL_DISTANCE); 0 if not reported. A GCS refuses larger rates before sending them.</field>
    </message>
    <message id="54102" name="SHAPESHIFTER_ROLL_SETPOINT">
      <description>Desired body rate of the rolling pair (GCS to companion). Stream at 2 Hz or more; the companion holds the last one for 1 s, then stops the roll.</description>
      <field type="uint8_t" name="target_system">System id of the companion.</field>
      <field type="uint8_t" name="target_component">Component id of the companion.</field>
      <field type="uint32_t" name="time_boot_ms" units="ms">Sender's timestamp.</field>
      <field type="float" name="body_rate_x" units="rad/s">Desired rate about x_P.</field>
      <field type="float" name="body_rate_y" units="rad/s">Desired rate about y_P, the roll axis; positive rolls the pair toward +x_P (v = omega_y l).</field>
      <field type="float" name="body_rate_z" units="rad/s">Desired rate about z_P.</field>
    </message>
    <message id="54103" name="SHAPESHIFTER_MOTOR_COMMAND">
      <description>Direct rotor speed command for one Cobot (companion to autopilot), at 250 Hz or more while rolling. PX4 &gt;= 1.14 has no MAVLink message for this. Accepted only while armed and docked (or in offboard); the autopilot stops the motors when no command came for its timeout.</description>
      <field type="uint8_t" name="target_system">System id of the Cobot.</field>
      <field type="uint8_t" name="target_component">Component id of the autopilot.</field>
      <field type="uint64_t" name="time_usec" units="us">Sender's timestamp (vehicle time in simulation).</field>
      <field type="uint32_t" name="seq">Sequence number, +1 per command to this Cobot; lets the receiver count losses.</field>
      <field type="float[4]" name="rotor_speed" units="rad/s">Rotor speeds in PX4 motor order (1..4), each &gt;= 0.</field>
      <field type="uint8_t" name="flags" enum="SHAPESHIFTER_MOTOR_FLAGS" display="bitmask">Command flags.</field>
    </message>
    <message id="54104" name="SHAPESHIFTER_ENERGY_STATUS">
      <description>Power and energy of one Cobot from the induced-velocity power model, and the range left (autopilot, 10 Hz).</description>
      <field type="uint64_t" name="time_usec" units="us">Timestamp (time since system boot).</field>
      <field type="float" name="electrical_power" units="W">Electrical power drawn by the rotors now.</field>
      <field type="float" name="energy_used" units="hJ">Energy drawn since boot [hJ = 100 J].</field>
      <field type="float" name="energy_remaining" units="hJ">Energy left in the battery [hJ = 100 J].</field>
      <field type="float" name="range_roll" units="m">Estimated range left rolling at the optimal speed (NaN if unknown).</field>
      <field type="float" name="range_fly" units="m">Estimated range left flying at the optimal speed (NaN if unknown).</field>
    </message>
    <message id="54105" name="SHAPESHIFTER_GROUND_ESTIMATE">
      <description>The ground's rolling resistance learnt by the companion while the docked pair rolls steadily: one estimate over the last few metres of steady rolling (companion, on every new estimate).</description>
      <field type="uint64_t" name="time_usec" units="us">Timestamp (the leading Cobot's time since boot) of the sample that completed the estimate.</field>
      <field type="float" name="north" units="m">Mean north position of the window in the leading Cobot's local frame.</field>
      <field type="float" name="east" units="m">Mean east position of the window in the leading Cobot's local frame.</field>
      <field type="float" name="crr">Rolling-resistance coefficient C_rr (dimensionless).</field>
      <field type="float" name="crr_sigma">One standard deviation of crr (dimensionless).</field>
      <field type="float" name="slope" units="rad">Slope along the direction of travel, positive uphill.</field>
      <field type="float" name="distance" units="m">Distance of steady rolling the estimate spans.</field>
      <field type="uint16_t" name="samples">IMU samples in the estimate (saturates at 65535).</field>
    </message>
  </messages>
</mavlink>
