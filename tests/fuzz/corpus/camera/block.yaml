width: 4
height: 3
fx: 2.5
fy: 2.5
cx: 2
cy: 1.5
