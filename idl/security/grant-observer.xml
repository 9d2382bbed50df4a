    <!-- An observer: sees which servers are live and their load, and nothing else. -->
    <grant name="@NAME@">
      <subject_name>@SUBJECT@</subject_name>
      <validity><not_before>@NOT_BEFORE@</not_before><not_after>@NOT_AFTER@</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
        <subscribe><topics><topic>snapplan_ServerStatus</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
