Attribute VB_Name = "SuspensionButtons"
' Suspension Kinematics: the macros behind the tool workbook's buttons and the
' add-in's ribbon. Each one asks Excel for what its command needs (a file, a comment)
' and runs the Python function of the same name in addin.excel.entry through xlwings's
' RunPython. Every check and every change to a workbook happens in Python; this module
' only collects input, so it stays small.
Option Explicit

Sub SK_Read()
    Dim path As String
    If Not SK_AskWorkbook("Read hardpoints: choose the CEVT template", path) Then Exit Sub
    RunPython "import addin.excel.entry; addin.excel.entry.read(" & SK_PyText(path) & ")"
End Sub

Sub SK_Vertical()
    Dim comment As String
    If Not SK_AskComment("Vertical", comment) Then Exit Sub
    RunPython "import addin.excel.entry; addin.excel.entry.vertical(" & SK_PyText(comment) & ")"
End Sub

Sub SK_Steering()
    Dim comment As String
    If Not SK_AskComment("Steering", comment) Then Exit Sub
    RunPython "import addin.excel.entry; addin.excel.entry.steering(" & SK_PyText(comment) & ")"
End Sub

Sub SK_Roll()
    Dim comment As String
    If Not SK_AskComment("Roll", comment) Then Exit Sub
    RunPython "import addin.excel.entry; addin.excel.entry.roll(" & SK_PyText(comment) & ")"
End Sub

Sub SK_Map()
    Dim comment As String
    If Not SK_AskComment("Map", comment) Then Exit Sub
    RunPython "import addin.excel.entry; addin.excel.entry.map(" & SK_PyText(comment) & ")"
End Sub

Sub SK_Export()
    Dim path As String, comment As String
    If Not SK_AskWorkbook("Export hardpoints: choose the CEVT template to write into", path) Then Exit Sub
    If Not SK_AskComment("Export", comment) Then Exit Sub
    RunPython "import addin.excel.entry; addin.excel.entry.export(" & SK_PyText(path) & ", " & SK_PyText(comment) & ")"
End Sub

Sub SK_Plot()
    RunPython "import addin.excel.entry; addin.excel.entry.plot()"
End Sub

Sub SK_Delete()
    RunPython "import addin.excel.entry; addin.excel.entry.delete()"
End Sub

Sub SK_Sensitivity()
    RunPython "import addin.excel.entry; addin.excel.entry.sensitivity()"
End Sub

Sub SK_Targets()
    Dim comment As String
    If Not SK_AskComment("Solve targets", comment) Then Exit Sub
    RunPython "import addin.excel.entry; addin.excel.entry.targets(" & SK_PyText(comment) & ")"
End Sub

Sub SK_Apply()
    ' The proposal to copy into Input: the active sheet when it is one, else typed (blank: the last).
    Dim answer As Variant, proposal As String
    If ActiveSheet.Name Like "## ## ## t*" Then proposal = ActiveSheet.Name
    answer = Application.InputBox("Proposal sheet to copy into Input (blank: the last one):", "Apply proposal", proposal, Type:=2)
    If VarType(answer) = vbBoolean Then Exit Sub
    RunPython "import addin.excel.entry; addin.excel.entry.apply(" & SK_PyText(CStr(answer)) & ")"
End Sub

Private Function SK_AskWorkbook(ByVal title As String, ByRef path As String) As Boolean
    ' Excel's file dialog; False when the user cancels.
    Dim answer As Variant
    answer = Application.GetOpenFilename("Excel workbooks (*.xlsx; *.xlsm),*.xlsx;*.xlsm", , title)
    If VarType(answer) = vbBoolean Then Exit Function
    path = CStr(answer)
    SK_AskWorkbook = True
End Function

Private Function SK_AskComment(ByVal title As String, ByRef comment As String) As Boolean
    ' A comment for the run or export (may be empty); False when the user cancels.
    Dim answer As Variant
    answer = Application.InputBox("Comment (shown with the result, may be left empty):", title, Type:=2)
    If VarType(answer) = vbBoolean Then Exit Function
    comment = CStr(answer)
    SK_AskComment = True
End Function

Private Function SK_PyText(ByVal text As String) As String
    ' text as a Python string literal that survives RunPython's cmd.exe command line:
    ' letters, digits and plain punctuation as they are, backslash and apostrophe
    ' escaped, everything else (quotes, %, &, ^, accented letters, ...) as \uXXXX.
    Dim i As Long, code As Long, ch As String, literal As String
    For i = 1 To Len(text)
        ch = Mid$(text, i, 1)
        code = AscW(ch) And &HFFFF&
        If ch = "\" Or ch = "'" Then
            literal = literal & "\" & ch
        ElseIf ch Like "[A-Za-z0-9 .,:;_+=/()#@$~{}-]" Then
            literal = literal & ch
        Else
            literal = literal & "\u" & Right$("000" & Hex$(code), 4)
        End If
    Next i
    SK_PyText = "'" & literal & "'"
End Function
