<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS participant defaults with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
  (lauv_msgs_py.core.dds.ensure_local_discovery sets FASTRTPS_DEFAULT_PROFILES_FILE /
  FASTDDS_DEFAULT_PROFILES_FILE here when the range is LOCALHOST and the user set no profiles
  file). rmw_fastrtps_cpp applies its LOCALHOST settings on top of this profile (unicast
  discovery to 127.0.0.1, a shared-memory and a UDPv4 transport); this profile only announces
  the participant's user-data locator as UDPv4 127.0.0.1, so writers of this machine send to it
  over UDP loopback and not through shared memory, through which a participant could stop
  receiving from every writer for a few hundred milliseconds (docs/realtime.md, "Start-up
  stall"). The port is Fast DDS's default user-unicast port of the domain and participant.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="lauv_localhost" is_default_profile="true">
    <rtps>
      <defaultUnicastLocatorList>
        <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
      </defaultUnicastLocatorList>
    </rtps>
  </participant>
</profiles>
