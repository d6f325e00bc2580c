Attribute VB_Name = "SuspensionRibbon"
' Suspension Kinematics add-in: the one callback of the "Suspension" ribbon tab.
' Every button of the tab carries its command in its Tag and calls SK_RibbonAction,
' which runs the same macro as the tool workbook's form button. The Python side works
' on the active workbook when it is called from the add-in.
Option Explicit

Sub SK_RibbonAction(control As Object)
    Select Case control.Tag
        Case "read": SK_Read
        Case "vertical": SK_Vertical
        Case "steering": SK_Steering
        Case "roll": SK_Roll
        Case "map": SK_Map
        Case "export": SK_Export
        Case "plot": SK_Plot
        Case "delete": SK_Delete
        Case "sensitivity": SK_Sensitivity
        Case "targets": SK_Targets
        Case "apply": SK_Apply
        Case Else: MsgBox "Unknown ribbon command '" & control.Tag & "'.", vbCritical, "Suspension Kinematics"
    End Select
End Sub
