<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS participant defaults for the processes of `uw-dataset live` (uw_dataset/cli/live.py
  points FASTRTPS_DEFAULT_PROFILES_FILE here unless you set a profiles file yourself).
  Fast DDS announces a participant 5 times 100 ms apart, then every 3 s: six processes
  starting at once on a busy machine often missed one another's first announcements, and
  the run then waited up to 3 s for the next. Here: 10 announcements 50 ms apart, then
  every 250 ms (lease 20 s, as the default). Everything else stays Fast DDS's default.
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
  </profiles>
</dds>
