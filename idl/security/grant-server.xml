    <!-- A server: takes requests and cancels from every client partition, replies into
         them, and publishes its status; and serves ROS 2 service requests (rq/, rr/). -->
    <grant name="@NAME@">
      <subject_name>@SUBJECT@</subject_name>
      <validity><not_before>@NOT_BEFORE@</not_before><not_after>@NOT_AFTER@</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
        <publish>
          <topics><topic>snapplan_PlanReply</topic></topics>
          <partitions><partition>snapplan/client/*</partition></partitions>
        </publish>
        <subscribe>
          <topics><topic>snapplan_PlanRequest</topic><topic>snapplan_CancelRequest</topic></topics>
          <partitions><partition>snapplan/client/*</partition></partitions>
        </subscribe>
        <publish><topics><topic>snapplan_ServerStatus</topic><topic>rr/*Reply</topic></topics></publish>
        <subscribe><topics><topic>rq/*Request</topic></topics></subscribe>
        <subscribe><topics><topic>snapplan_ServerStatus</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
