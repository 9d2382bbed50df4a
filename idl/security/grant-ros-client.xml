    <!-- A ROS 2 client of the service (docs/ros2.md): requests on rq/...Request, responses on
         rr/...Reply, in the default partition as ROS 2 has it. As in ROS 2, every client of
         a service may read every response (each takes the ones with its own writer id). -->
    <grant name="@NAME@">
      <subject_name>@SUBJECT@</subject_name>
      <validity><not_before>@NOT_BEFORE@</not_before><not_after>@NOT_AFTER@</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
        <publish><topics><topic>rq/*Request</topic></topics></publish>
        <subscribe><topics><topic>rr/*Reply</topic><topic>snapplan_ServerStatus</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
