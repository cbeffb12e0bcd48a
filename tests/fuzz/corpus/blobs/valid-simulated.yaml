# lightcap probe blobs; format: docs/formats.md, "Probe blobs".
format: lightcap.blobs/1
camera_id: probe
probes:
  - probe_index: 0
    blobs:
      - {x: 3962.487065775279, y: 1132.5454532293986, brightness_sum: 42.035962226399185, area_px: 2328.6746381593643, saturated: false}
      - {x: 1846.93046117566, y: 2300.7511724074152, brightness_sum: 183.54496922072676, area_px: 15220.218476723881, saturated: false}
  - probe_index: 1
    blobs:
      - {x: 4335.2027028148423, y: 977.88927664932976, brightness_sum: 22.793238070752732, area_px: 2827.6545832429229, saturated: false}
      - {x: 3076.1875152428843, y: 2809.9432868221779, brightness_sum: 242.98042418075005, area_px: 7149.0870713144259, saturated: false}
  - probe_index: 2
    blobs:
      - {x: 4511.5898534127027, y: 2514.2780156488852, brightness_sum: 32.591250327555095, area_px: 6605.2919725061665, saturated: false}
      - {x: 2747.6973160348243, y: 3242.823616648152, brightness_sum: 44.21498364597111, area_px: 1647.0236371169067, saturated: false}
  - probe_index: 3
    blobs:
      - {x: 2038.5043257331581, y: 2879.1816150809655, brightness_sum: 86.494976296329455, area_px: 3406.4730628915308, saturated: false}
      - {x: 4106.1391940547101, y: 3205.3771320969549, brightness_sum: 31.167653301395813, area_px: 2907.5326500524857, saturated: false}
