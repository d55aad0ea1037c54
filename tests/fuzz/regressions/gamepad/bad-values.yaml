preset: mode1
deadzone: 0x1p-3
axes:
  forward: {stick: righty, centre: 0.6, travel: .inf}
  left: "-"
buttons: {camera: "\e]0;x\a"}
mappings: "a: b # c"
