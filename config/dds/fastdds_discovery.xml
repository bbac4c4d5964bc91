<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS participant defaults for `lauv run` (the runner points FASTDDS_DEFAULT_PROFILES_FILE
  here unless you set it yourself). Seven node processes start at once on a small machine;
  with Fast DDS's defaults (5 initial announcements 100 ms apart, then one every 3 s) a
  participant that is still importing misses the burst and is found up to 3 s later. Twenty
  announcements (2 s) and a 1 s announcement period take the graph's connect time from
  3.6-5.9 s to 2.1-3.4 s here. Discovery range and transports are untouched: rmw_fastrtps_cpp
  still applies ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST on top of this profile.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="lauv_fast_discovery" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>20</count>
            <period><sec>0</sec><nanosec>100000000</nanosec></period>
          </initialAnnouncements>
          <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          <leaseDuration><sec>10</sec></leaseDuration>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
