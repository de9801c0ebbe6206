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
