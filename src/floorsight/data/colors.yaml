# Named HSV ranges in OpenCV units (H 0-179, S/V 0-255).
# A range whose lower hue is above its upper hue wraps through 0 (red).
# blue is the coloured-pillars course value; the others are tuned on the simulator worlds
# with `floorsight tune`.
blue:
  lower: [115, 224, 100]
  upper: [130, 255, 255]
red:
  lower: [170, 150, 80]
  upper: [8, 255, 255]
green:
  lower: [50, 150, 80]
  upper: [70, 255, 255]
turquoise:
  lower: [80, 150, 80]
  upper: [95, 255, 255]
yellow:
  lower: [22, 120, 80]
  upper: [35, 255, 255]
magenta:
  lower: [140, 120, 80]
  upper: [160, 255, 255]
