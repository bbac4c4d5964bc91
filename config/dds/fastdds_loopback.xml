<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS participant on loopback only (lauv_msgs_py.core.dds.ensure_local_discovery sets
  FASTRTPS_DEFAULT_PROFILES_FILE / FASTDDS_DEFAULT_PROFILES_FILE here, with
  ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT, when the user set neither a discovery range nor a
  profiles file). rmw_fastrtps_cpp's own LOCALHOST range still adds a UDPv4 transport without an
  interface whitelist, whose sockets bind 0.0.0.0; with SYSTEM_DEFAULT the rmw leaves the
  transports to this profile:
  - UDPv4 restricted to 127.0.0.1 (every socket, input and output, bound to loopback),
    maxInitialPeersRange 32 as the rmw's LOCALHOST transport (participants per host and domain);
  - no shared-memory transport: through it, a participant could stop receiving from every writer
    for a few hundred milliseconds (docs/realtime.md, "Start-up stall"); data between the
    processes of this machine goes over UDP loopback;
  - discovery by unicast to 127.0.0.1 (the initial peer), no multicast locator.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>lauv_udp_loopback</transport_id>
      <type>UDPv4</type>
      <maxInitialPeersRange>32</maxInitialPeersRange>
      <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="lauv_loopback" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>lauv_udp_loopback</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <builtin>
        <metatrafficUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </initialPeersList>
      </builtin>
    </rtps>
  </participant>
</profiles>
