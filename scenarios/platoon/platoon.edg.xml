<edges>
  <edge id="road" from="start" to="end" numLanes="1" speed="40"/>
</edges>
