<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS defaults for the processes of `uw-dataset live` (uw_dataset/cli/live.py points
  FASTRTPS_DEFAULT_PROFILES_FILE here unless you set a profiles file yourself).
  Participants: Fast DDS announces one 5 times 100 ms apart, then every 3 s; six processes
  starting at once on a busy machine often missed one another's first announcements, and
  the run waited up to 3 s for the next. Here: 10 announcements 50 ms apart, then every
  250 ms (lease 20 s, as the default).
  Writers: a reliable sample the reader missed is sent again after the writer's next
  heartbeat, every 3 s by default: a lockstep run then stood still for 3 s (seen in about
  one run in four). Here every 50 ms. Everything else stays Fast DDS's default.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="uw_dataset_live" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>20</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period><sec>0</sec><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <data_writer profile_name="uw_dataset_live_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
