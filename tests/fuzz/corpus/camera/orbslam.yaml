%YAML:1.0
Camera.fx: 517.3
Camera.fy: 516.5
Camera.cx: 318.6
Camera.cy: 255.3
Camera.k1: 0.0
Camera.k2: 0
Camera.width: 640
Camera.height: 480
