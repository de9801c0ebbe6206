<!-- Thesis Listing 4.1 (Example 1): remove the tabletop, the robot, and everything outside the
     workspace. -->
<pointcloudfilter>
  <primitivegroup id="Tabletop" regex="tabletop" />
  <primitivegroup id="Robot"
    regex="rh_\w+|ra_\w+|lh_\w+|la_\w+" padding="0.01" />
  <primitivegroup id="Workspace" regex="workspace" />
  <remove>
    <group id="Tabletop" part="inner" />
    <group id="Robot" part="inner" />
    <group id="Workspace" part="outer" />
  </remove>
</pointcloudfilter>
