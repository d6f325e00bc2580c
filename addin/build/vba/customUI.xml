<customUI xmlns="http://schemas.microsoft.com/office/2006/01/customui">
  <ribbon startFromScratch="false">
    <tabs>
      <tab id="SK_Tab" label="Suspension">
        <group id="SK_InputGroup" label="Input">
          <button id="SK_ReadButton" label="Read" size="large" imageMso="FileOpen" tag="read"
                  onAction="SuspensionRibbon.SK_RibbonAction"
                  screentip="Read hardpoints"
                  supertip="Choose a CEVT template; its hardpoints go into the Input sheet of the active workbook (the tool sheets are added when it has none)."/>
          <button id="SK_ExportButton" label="Export" size="large" imageMso="FileSaveAs" tag="export"
                  onAction="SuspensionRibbon.SK_RibbonAction"
                  screentip="Export hardpoints"
                  supertip="Write the Input hardpoints back into a CEVT template, in its next free columns with date and comment."/>
        </group>
        <group id="SK_RunGroup" label="Run">
          <button id="SK_VerticalButton" label="Vertical" size="large" imageMso="MacroPlay" tag="vertical"
                  onAction="SuspensionRibbon.SK_RibbonAction"
                  screentip="Vertical run"
                  supertip="Solve parallel wheel travel from rebound to bump; the run lands on its own sheet."/>
          <button id="SK_SteeringButton" label="Steering" size="large" imageMso="MacroPlay" tag="steering"
                  onAction="SuspensionRibbon.SK_RibbonAction"
                  screentip="Steering run"
                  supertip="Solve rack travel from one end to the other; the run lands on its own sheet."/>
          <button id="SK_RollButton" label="Roll" size="large" imageMso="MacroPlay" tag="roll"
                  onAction="SuspensionRibbon.SK_RibbonAction"
                  screentip="Roll run"
                  supertip="Solve both wheels of the axle in roll (opposite wheel travel) from -roll_deg to +roll_deg: camber to ground, roll steer, roll centre height and migration; the run lands on its own sheet."/>
          <button id="SK_MapButton" label="Map" size="large" imageMso="MacroPlay" tag="map"
                  onAction="SuspensionRibbon.SK_RibbonAction"
                  screentip="Bump-steer map"
                  supertip="Solve wheel travel from rebound to bump at each rack position of map_rack_mm (toe, camber, caster, KPI, track); the run lands on its own sheet."/>
        </group>
        <group id="SK_FigureGroup" label="Figures">
          <button id="SK_PlotButton" label="Plot" size="large" imageMso="MacroPlay" tag="plot"
                  onAction="SuspensionRibbon.SK_RibbonAction"
                  screentip="Plot runs"
                  supertip="Draw the runs flagged 1 on the active figure sheet (Vertical, Steering, Roll or Map figure)."/>
          <button id="SK_DeleteButton" label="Delete" size="large" imageMso="Delete" tag="delete"
                  onAction="SuspensionRibbon.SK_RibbonAction"
                  screentip="Delete figures"
                  supertip="Remove the charts and plotted data from the active figure sheet."/>
        </group>
        <group id="SK_DesignGroup" label="Design assistance">
          <button id="SK_SensitivityButton" label="Sensitivity" size="large" imageMso="MacroPlay" tag="sensitivity"
                  onAction="SuspensionRibbon.SK_RibbonAction"
                  screentip="Sensitivity table"
                  supertip="Which hardpoint coordinate moves which characteristic and gain, and by how much (per mm); the spread of each for the tolerances on the Sensitivity sheet."/>
          <button id="SK_TargetsButton" label="Solve targets" size="large" imageMso="MacroPlay" tag="targets"
                  onAction="SuspensionRibbon.SK_RibbonAction"
                  screentip="Solve targets"
                  supertip="Move the free coordinates of the Targets sheet, within their bounds, until its targets are met; the proposal lands on its own sheet and Input is not changed."/>
          <button id="SK_ApplyButton" label="Apply proposal" size="large" imageMso="Paste" tag="apply"
                  onAction="SuspensionRibbon.SK_RibbonAction"
                  screentip="Apply proposal"
                  supertip="Copy a proposal sheet's hardpoints into Input (its Input values stay listed on the proposal sheet, to go back)."/>
        </group>
      </tab>
    </tabs>
  </ribbon>
</customUI>
