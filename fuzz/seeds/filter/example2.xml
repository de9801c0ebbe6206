<!-- Thesis Listing 4.2 (Example 2): remove all points that belong to neither the garment nor the
     person. -->
<pointcloudfilter>
  <primitivegroup id="Garment" regex="garment_\w+" />
  <primitivegroup id="Person" regex="person_\w+" />
  <remove>
    <intersection>
      <group id="Garment" part="outer" />
      <group id="Person" part="outer" />
    </intersection>
  </remove>
</pointcloudfilter>
