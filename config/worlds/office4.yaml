# Mantis world (format: src/mantis_sim/WORLD_FORMAT.md)
mantis_world: 1
name: office4_seed4
seed: 4
materials:
  cabinet_metal: {albedo: [0.6, 0.62, 0.65], laser_reflectance: 0.45, specular: 0.4, shininess: 60}
  carpet: {albedo: [0.32, 0.33, 0.36], laser_reflectance: 0.3, specular: 0, shininess: 10}
  chair_fabric: {albedo: [0.15, 0.18, 0.3], laser_reflectance: 0.12, specular: 0, shininess: 10}
  corridor_floor: {albedo: [0.55, 0.52, 0.48], laser_reflectance: 0.5, specular: 0.15, shininess: 30}
  desk_laminate: {albedo: [0.7, 0.62, 0.5], laser_reflectance: 0.6, specular: 0.1, shininess: 40}
  desk_white: {albedo: [0.85, 0.85, 0.82], laser_reflectance: 0.8, specular: 0.1, shininess: 40}
  door_wood: {albedo: [0.55, 0.38, 0.22], laser_reflectance: 0.4, specular: 0.1, shininess: 30}
  shelf_wood: {albedo: [0.5, 0.36, 0.24], laser_reflectance: 0.35, specular: 0.05, shininess: 20}
  wall_paint: {albedo: [0.78, 0.77, 0.72], laser_reflectance: 0.75, specular: 0, shininess: 10}
rooms:
  - {id: corridor, kind: corridor, min: [0, 0], max: [8, 2], floor_material: corridor_floor}
  - {id: office00, kind: office, min: [0, 2], max: [4, 6], floor_material: carpet}
  - {id: office01, kind: office, min: [0, -4], max: [4, 0], floor_material: carpet}
  - {id: office02, kind: office, min: [4, 2], max: [8, 6], floor_material: carpet}
  - {id: office03, kind: office, min: [4, -4], max: [8, 0], floor_material: carpet}
walls:
  - {id: corridor_south, start: [0, 0], end: [8, 0], thickness: 0.12, height: 2.6, material: wall_paint}
  - {id: corridor_north, start: [0, 2], end: [8, 2], thickness: 0.12, height: 2.6, material: wall_paint}
  - {id: west, start: [0, -4], end: [0, 6], thickness: 0.12, height: 2.6, material: wall_paint}
  - {id: east, start: [8, 6], end: [8, -4], thickness: 0.12, height: 2.6, material: wall_paint}
  - {id: north_outer, start: [0, 6], end: [8, 6], thickness: 0.12, height: 2.6, material: wall_paint}
  - {id: south_outer, start: [0, -4], end: [8, -4], thickness: 0.12, height: 2.6, material: wall_paint}
  - {id: divider_n01, start: [4, 2], end: [4, 6], thickness: 0.12, height: 2.6, material: wall_paint}
  - {id: divider_s01, start: [4, -4], end: [4, 0], thickness: 0.12, height: 2.6, material: wall_paint}
doorways:
  - {id: doorway00, wall: corridor_north, center: 0.9252, width: 0.9, height: 2.05}
  - {id: doorway01, wall: corridor_south, center: 0.7164, width: 0.9, height: 2.05}
  - {id: doorway02, wall: corridor_north, center: 4.9324, width: 0.9, height: 2.05}
  - {id: doorway03, wall: corridor_south, center: 4.7407, width: 0.9, height: 2.05}
doors:
  - id: door00
    doorway: doorway00
    hinge: start
    swing: positive
    thickness: 0.04
    latched: false
    locked: false
    open_angle: 0
    material: door_wood
    handle: {height: 1.0109, length: 0.12, edge_offset: 0.065, standoff: 0.06, diameter: 0.02}
  - id: door01
    doorway: doorway01
    hinge: start
    swing: negative
    thickness: 0.04
    latched: false
    locked: false
    open_angle: 0
    material: door_wood
    handle: {height: 1.0344, length: 0.12, edge_offset: 0.065, standoff: 0.06, diameter: 0.02}
  - id: door02
    doorway: doorway02
    hinge: start
    swing: positive
    thickness: 0.04
    latched: false
    locked: false
    open_angle: 0
    material: door_wood
    handle: {height: 0.9626, length: 0.12, edge_offset: 0.065, standoff: 0.06, diameter: 0.02}
  - id: door03
    doorway: doorway03
    hinge: end
    swing: negative
    thickness: 0.04
    latched: false
    locked: false
    open_angle: 0
    material: door_wood
    handle: {height: 0.9867, length: 0.12, edge_offset: 0.065, standoff: 0.06, diameter: 0.02}
furniture:
  - {id: desk00, type: desk, room: office00, pose: [2.2282, 5.563, -1.5708], size: [0.7141, 1.2898, 0.7479], material: desk_laminate}
  - {id: desk00_chair, type: chair, room: office00, pose: [1.9333, 5.406, -1.6357], size: [0.44, 0.44, 0.46], material: chair_fabric}
  - {id: desk00_drawers, type: cabinet, room: office00, pose: [2.5731, 5.583, -1.5708], size: [0.5641, 0.4, 0.6279], material: cabinet_metal}
  - {id: desk01, type: desk, room: office00, pose: [3.5384, 4.0345, 3.1416], size: [0.7633, 1.2021, 0.7429], material: desk_white}
  - {id: desk01_chair, type: chair, room: office00, pose: [3.3567, 4.2855, 3.2091], size: [0.44, 0.44, 0.46], material: chair_fabric}
  - {id: desk01_drawers, type: cabinet, room: office00, pose: [3.5584, 3.7335, 3.1416], size: [0.6133, 0.4, 0.6229], material: cabinet_metal}
  - {id: shelf00, type: shelf, room: office00, pose: [0.245, 4.2728, 0], size: [0.35, 0.8533, 1.8576], material: shelf_wood}
  - {id: desk02, type: desk, room: office01, pose: [1.2052, -3.5265, 1.5708], size: [0.787, 1.5341, 0.7304], material: desk_laminate}
  - {id: desk02_chair, type: chair, room: office01, pose: [0.7881, -3.333, 1.496], size: [0.44, 0.44, 0.46], material: chair_fabric}
  - {id: desk02_drawers, type: cabinet, room: office01, pose: [1.6723, -3.5465, 1.5708], size: [0.637, 0.4, 0.6104], material: cabinet_metal}
  - {id: desk03, type: desk, room: office01, pose: [3.5586, -2.0082, -3.1416], size: [0.7229, 1.2845, 0.7272], material: desk_white}
  - {id: desk03_chair, type: chair, room: office01, pose: [3.3972, -1.7159, -3.3078], size: [0.44, 0.44, 0.46], material: chair_fabric}
  - {id: desk03_drawers, type: cabinet, room: office01, pose: [3.5786, -2.3505, -3.1416], size: [0.5729, 0.4, 0.6072], material: cabinet_metal}
  - {id: shelf01, type: shelf, room: office01, pose: [0.245, -1.9552, 0], size: [0.35, 0.8278, 1.8308], material: shelf_wood}
  - {id: desk04, type: desk, room: office02, pose: [6.0842, 5.5357, -1.5708], size: [0.7686, 1.5788, 0.7326], material: desk_white}
  - {id: desk04_chair, type: chair, room: office02, pose: [5.6448, 5.3514, -1.4307], size: [0.44, 0.44, 0.46], material: chair_fabric}
  - {id: desk04_drawers, type: cabinet, room: office02, pose: [6.5736, 5.5557, -1.5708], size: [0.6186, 0.4, 0.6126], material: cabinet_metal}
  - {id: desk05, type: desk, room: office02, pose: [7.5351, 4.0961, 3.1416], size: [0.7698, 1.3425, 0.7562], material: desk_laminate}
  - {id: desk05_chair, type: chair, room: office02, pose: [7.3502, 4.4173, 3.2433], size: [0.44, 0.44, 0.46], material: chair_fabric}
  - {id: desk05_drawers, type: cabinet, room: office02, pose: [7.5551, 3.7249, 3.1416], size: [0.6198, 0.4, 0.6362], material: cabinet_metal}
  - {id: shelf02, type: shelf, room: office02, pose: [4.245, 3.7739, 0], size: [0.35, 0.816, 1.6179], material: shelf_wood}
  - {id: desk06, type: desk, room: office03, pose: [6.2484, -3.544, 1.5708], size: [0.7521, 1.3228, 0.7533], material: desk_white}
  - {id: desk06_chair, type: chair, room: office03, pose: [6.5598, -3.3679, 1.8332], size: [0.44, 0.44, 0.46], material: chair_fabric}
  - {id: desk06_drawers, type: cabinet, room: office03, pose: [5.887, -3.564, 1.5708], size: [0.6021, 0.4, 0.6333], material: cabinet_metal}
  - {id: desk07, type: desk, room: office03, pose: [7.5636, -2.4792, -3.1416], size: [0.7129, 1.5325, 0.7515], material: desk_laminate}
  - {id: desk07_chair, type: chair, room: office03, pose: [7.4071, -2.8954, -3.1527], size: [0.44, 0.44, 0.46], material: chair_fabric}
  - {id: desk07_drawers, type: cabinet, room: office03, pose: [7.5836, -2.013, -3.1416], size: [0.5629, 0.4, 0.6315], material: cabinet_metal}
  - {id: shelf03, type: shelf, room: office03, pose: [4.245, -1.8857, 0], size: [0.35, 0.9855, 1.671], material: shelf_wood}
objects:
  - id: monitor_00
    class: monitor
    support: desk00
    seed: 1771554665
    pose: {xyz: [2.083, 5.7601, 0.7479], rpy: [0, 0, -1.5708]}
    params: {picture: 3, screen_height: 0.3366, screen_width: 0.5266, stand_height: 0.0979}
  - id: keyboard_00
    class: keyboard
    support: desk00
    seed: 310454219
    pose: {xyz: [2.0668, 5.406, 0.7479], rpy: [0, 0, -1.5708]}
    params: {color_b: 0.131, color_g: 0.122, color_r: 0.074, height: 0.022, length: 0.3714, width: 0.1248}
  - id: monitor_01
    class: monitor
    support: desk01
    seed: 4207419813
    pose: {xyz: [3.76, 4.1572, 0.7429], rpy: [0, 0, -3.1416]}
    params: {picture: 3, screen_height: 0.3242, screen_width: 0.4951, stand_height: 0.1353}
  - id: keyboard_01
    class: keyboard
    support: desk01
    seed: 3765796645
    pose: {xyz: [3.3567, 4.1325, 0.7429], rpy: [0, 0, -3.1416]}
    params: {color_b: 0.13, color_g: 0.098, color_r: 0.076, height: 0.0214, length: 0.4508, width: 0.1282}
  - id: monitor_02
    class: monitor
    support: desk02
    seed: 3148205513
    pose: {xyz: [1.0303, -3.76, 0.7304], rpy: [0, 0, 1.5708]}
    params: {picture: 0, screen_height: 0.3344, screen_width: 0.5484, stand_height: 0.071}
  - id: keyboard_02
    class: keyboard
    support: desk02
    seed: 3210465778
    pose: {xyz: [0.9946, -3.333, 0.7304], rpy: [0, 0, 1.5708]}
    params: {color_b: 0.129, color_g: 0.067, color_r: 0.098, height: 0.0259, length: 0.4415, width: 0.1213}
  - id: monitor_03
    class: monitor
    support: desk03
    seed: 1492292132
    pose: {xyz: [3.7601, -2.0035, 0.7272], rpy: [0, 0, 3.1416]}
    params: {picture: 0, screen_height: 0.2638, screen_width: 0.498, stand_height: 0.1054}
  - id: keyboard_03
    class: keyboard
    support: desk03
    seed: 1985689491
    pose: {xyz: [3.3972, -1.9152, 0.7272], rpy: [0, 0, 3.1416]}
    params: {color_b: 0.847, color_g: 0.801, color_r: 0.845, height: 0.0205, length: 0.4013, width: 0.1573}
  - id: monitor_04
    class: monitor
    support: desk04
    seed: 532638742
    pose: {xyz: [5.9424, 5.76, 0.7326], rpy: [0, 0, -1.5708]}
    params: {picture: 3, screen_height: 0.3147, screen_width: 0.4583, stand_height: 0.1031}
  - id: keyboard_04
    class: keyboard
    support: desk04
    seed: 3235021260
    pose: {xyz: [5.9943, 5.3514, 0.7326], rpy: [0, 0, -1.5708]}
    params: {color_b: 0.06, color_g: 0.109, color_r: 0.139, height: 0.0269, length: 0.3806, width: 0.1388}
  - id: monitor_05
    class: monitor
    support: desk05
    seed: 1755038668
    pose: {xyz: [7.76, 3.994, 0.7562], rpy: [0, 0, -3.1416]}
    params: {picture: 3, screen_height: 0.3301, screen_width: 0.5778, stand_height: 0.1035}
  - id: keyboard_05
    class: keyboard
    support: desk05
    seed: 4001573876
    pose: {xyz: [7.3502, 3.9052, 0.7562], rpy: [0, 0, -3.1416]}
    params: {color_b: 0.895, color_g: 0.848, color_r: 0.841, height: 0.0222, length: 0.4075, width: 0.137}
  - id: monitor_06
    class: monitor
    support: desk06
    seed: 4048375423
    pose: {xyz: [6.4123, -3.76, 0.7533], rpy: [0, 0, 1.5708]}
    params: {picture: 0, screen_height: 0.292, screen_width: 0.5224, stand_height: 0.1009}
  - id: keyboard_06
    class: keyboard
    support: desk06
    seed: 2411488691
    pose: {xyz: [6.4192, -3.3679, 0.7533], rpy: [0, 0, 1.5708]}
    params: {color_b: 0.052, color_g: 0.1, color_r: 0.149, height: 0.024, length: 0.4348, width: 0.1359}
  - id: monitor_07
    class: monitor
    support: desk07
    seed: 3233338139
    pose: {xyz: [7.7601, -2.2834, 0.7515], rpy: [0, 0, 3.1416]}
    params: {picture: 1, screen_height: 0.2657, screen_width: 0.5317, stand_height: 0.1325}
  - id: keyboard_07
    class: keyboard
    support: desk07
    seed: 158319181
    pose: {xyz: [7.4072, -2.3796, 0.7515], rpy: [0, 0, 3.1416]}
    params: {color_b: 0.115, color_g: 0.068, color_r: 0.087, height: 0.0278, length: 0.4472, width: 0.1528}
  - id: paper_cup_00
    class: paper_cup
    support: desk00
    seed: 4078797055
    pose: {xyz: [2.0401, 5.2589, 0.7479], rpy: [0, 0, 0.1981]}
    params: {band: 1, band_b: 0.088, band_g: 0.07, band_r: 0.784, color_b: 0.614, color_g: 0.753, color_r: 0.899, height: 0.0919, lid: 0, radius_bottom: 0.0278, radius_top: 0.0415}
  - id: mug_00
    class: mug
    support: desk01
    seed: 2103198831
    pose: {xyz: [3.8138, 3.556, 0.7429], rpy: [0, 0, -0.8143]}
    params: {band: 1, band_b: 0.636, band_center: 0.6769, band_g: 0.235, band_height: 0.0666, band_r: 0.513, color_b: 0.133, color_g: 0.118, color_r: 0.732, handle: 1, handle_radius: 0.0243, handle_thickness: 0.0072, height: 0.112, print: 0, radius: 0.0418, taper: 0, wall: 0.0062}
  - id: mug_01
    class: mug
    support: desk02
    seed: 1759181621
    pose: {xyz: [1.4508, -3.5701, 0.7304], rpy: [0, 0, 2.7534]}
    params: {band: 1, band_b: 0.798, band_center: 0.7487, band_g: 0.25, band_height: 0.089, band_r: 0.149, color_b: 0.166, color_g: 0.76, color_r: 0.909, handle: 1, handle_radius: 0.033, handle_thickness: 0.0077, height: 0.0961, print: 3, radius: 0.0458, taper: 0, wall: 0.0041}
  - id: paper_cup_01
    class: paper_cup
    support: desk03
    seed: 4283817509
    pose: {xyz: [3.4887, -2.4926, 0.7272], rpy: [0, 0, 2.6538]}
    params: {band: 0, band_b: 0.139, band_g: 0.06, band_r: 0.803, color_b: 0.817, color_g: 0.967, color_r: 0.937, height: 0.0935, lid: 1, radius_bottom: 0.0231, radius_top: 0.0435}
  - id: stapler_00
    class: stapler
    support: desk04
    seed: 4160423709
    pose: {xyz: [5.432, 5.8501, 0.7326], rpy: [0, 0, 0.3616]}
    params: {color_b: 0.6, color_g: 0.2, color_r: 0.132, height: 0.053, length: 0.178, open: 0, open_angle: 0.697, width: 0.0481}
  - id: stapler_01
    class: stapler
    support: desk05
    seed: 2962605279
    pose: {xyz: [7.6788, 4.7452, 0.7562], rpy: [0, 0, -0.3018]}
    params: {color_b: 0.103, color_g: 0.132, color_r: 0.673, height: 0.0445, length: 0.1367, open: 0, open_angle: 0.4443, width: 0.0335}
  - id: mug_02
    class: mug
    support: desk06
    seed: 951682823
    pose: {xyz: [5.6587, -3.5853, 0.7533], rpy: [0, 0, 1.8082]}
    params: {band: 0, band_b: 0.762, band_center: 0.7474, band_g: 0.343, band_height: 0.1833, band_r: 0.106, color_b: 0.947, color_g: 0.895, color_r: 0.902, handle: 1, handle_radius: 0.0301, handle_thickness: 0.0067, height: 0.1003, print: 0, radius: 0.0358, taper: 0.2345, wall: 0.0064}
  - id: mug_03
    class: mug
    support: desk07
    seed: 378431998
    pose: {xyz: [7.7809, -2.656, 0.7515], rpy: [0, 0, 0.5272]}
    params: {band: 0, band_b: 0.06, band_center: 0.7526, band_g: 0.15, band_height: 0.1505, band_r: 0.784, color_b: 0.582, color_g: 0.245, color_r: 0.127, handle: 1, handle_radius: 0.0259, handle_thickness: 0.006, height: 0.1103, print: 0, radius: 0.0374, taper: 0, wall: 0.0051}
  - id: mug_04
    class: mug
    support: desk00
    seed: 3167332123
    pose: {xyz: [2.7262, 5.3055, 0.7479], rpy: [0, 0, -2.6172]}
    params: {band: 1, band_b: 0.224, band_center: 0.6399, band_g: 0.619, band_height: 0.1796, band_r: 0.12, color_b: 0.295, color_g: 0.587, color_r: 0.17, handle: 1, handle_radius: 0.0235, handle_thickness: 0.0053, height: 0.0949, print: 1, radius: 0.0371, taper: 0.1976, wall: 0.0057}
  - id: mug_05
    class: mug
    support: desk01
    seed: 1742722554
    pose: {xyz: [3.7023, 4.5828, 0.7429], rpy: [0, 0, -0.1778]}
    params: {band: 1, band_b: 0.231, band_center: 0.6083, band_g: 0.574, band_height: 0.0773, band_r: 0.111, color_b: 0.699, color_g: 0.589, color_r: 0.635, handle: 1, handle_radius: 0.0265, handle_thickness: 0.0057, height: 0.1039, print: 1, radius: 0.0386, taper: 0, wall: 0.0053}
  - id: stapler_02
    class: stapler
    support: desk02
    seed: 3688177966
    pose: {xyz: [1.6612, -3.5175, 0.7304], rpy: [0, 0, 1.9676]}
    params: {color_b: 0.614, color_g: 0.601, color_r: 0.637, height: 0.0621, length: 0.1375, open: 1, open_angle: 0.6525, width: 0.0476}
  - id: mug_06
    class: mug
    support: desk03
    seed: 585641078
    pose: {xyz: [3.5387, -1.4823, 0.7272], rpy: [0, 0, 0.6785]}
    params: {band: 1, band_b: 0.061, band_center: 0.3651, band_g: 0.1, band_height: 0.1199, band_r: 0.835, color_b: 0.586, color_g: 0.207, color_r: 0.058, handle: 1, handle_radius: 0.0229, handle_thickness: 0.006, height: 0.1013, print: 0, radius: 0.0386, taper: 0, wall: 0.0069}
  - id: mug_07
    class: mug
    support: desk04
    seed: 4130699049
    pose: {xyz: [6.4576, 5.1868, 0.7326], rpy: [0, 0, 1.4194]}
    params: {band: 0, band_b: 0.065, band_center: 0.4084, band_g: 0.652, band_height: 0.1177, band_r: 0.893, color_b: 0.064, color_g: 0.144, color_r: 0.74, handle: 1, handle_radius: 0.0221, handle_thickness: 0.009, height: 0.0953, print: 1, radius: 0.0381, taper: 0, wall: 0.0043}
  - id: stapler_03
    class: stapler
    support: desk05
    seed: 1873340201
    pose: {xyz: [7.6205, 3.6556, 0.7562], rpy: [0, 0, -1.6518]}
    params: {color_b: 0.646, color_g: 0.552, color_r: 0.636, height: 0.0512, length: 0.1847, open: 1, open_angle: 0.7545, width: 0.0441}
  - id: mug_08
    class: mug
    support: desk06
    seed: 772448304
    pose: {xyz: [5.8004, -3.6163, 0.7533], rpy: [0, 0, -1.3013]}
    params: {band: 0, band_b: 0.052, band_center: 0.5973, band_g: 0.082, band_height: 0.0919, band_r: 0.764, color_b: 0.151, color_g: 0.83, color_r: 0.943, handle: 1, handle_radius: 0.0257, handle_thickness: 0.0085, height: 0.098, print: 3, radius: 0.0446, taper: 0.2848, wall: 0.0063}
  - id: stapler_04
    class: stapler
    support: desk07
    seed: 3734155883
    pose: {xyz: [7.4475, -3.1714, 0.7515], rpy: [0, 0, -1.597]}
    params: {color_b: 0.124, color_g: 0.084, color_r: 0.058, height: 0.0544, length: 0.1858, open: 1, open_angle: 1.0742, width: 0.0399}
  - id: paper_cup_02
    class: paper_cup
    support: desk00
    seed: 448889543
    pose: {xyz: [2.712, 5.5028, 0.7479], rpy: [0, 0, -2.0568]}
    params: {band: 1, band_b: 0.558, band_g: 0.243, band_r: 0.472, color_b: 0.841, color_g: 0.965, color_r: 0.963, height: 0.0996, lid: 0, radius_bottom: 0.0274, radius_top: 0.0366}
  - id: mug_09
    class: mug
    support: desk01
    seed: 2715667188
    pose: {xyz: [3.6486, 3.6762, 0.7429], rpy: [0, 0, 2.524]}
    params: {band: 1, band_b: 0.061, band_center: 0.384, band_g: 0.087, band_height: 0.2233, band_r: 0.813, color_b: 0.159, color_g: 0.848, color_r: 0.948, handle: 1, handle_radius: 0.0288, handle_thickness: 0.0066, height: 0.1008, print: 3, radius: 0.0432, taper: 0, wall: 0.005}
  - id: mug_10
    class: mug
    support: desk02
    seed: 162114320
    pose: {xyz: [1.289, -3.2573, 0.7304], rpy: [0, 0, 2.0981]}
    params: {band: 1, band_b: 0.79, band_center: 0.6414, band_g: 0.317, band_height: 0.0553, band_r: 0.074, color_b: 0.092, color_g: 0.085, color_r: 0.746, handle: 1, handle_radius: 0.0242, handle_thickness: 0.0075, height: 0.1137, print: 3, radius: 0.0415, taper: 0, wall: 0.0067}
  - id: paper_cup_03
    class: paper_cup
    support: desk03
    seed: 633488676
    pose: {xyz: [3.27, -1.4545, 0.7272], rpy: [0, 0, -2.384]}
    params: {band: 0, band_b: 0.233, band_g: 0.649, band_r: 0.1, color_b: 0.857, color_g: 0.933, color_r: 0.913, height: 0.0882, lid: 0, radius_bottom: 0.0227, radius_top: 0.0449}
  - id: mug_11
    class: mug
    support: desk04
    seed: 293494989
    pose: {xyz: [6.3779, 5.7316, 0.7326], rpy: [0, 0, -2.4797]}
    params: {band: 0, band_b: 0.753, band_center: 0.7895, band_g: 0.328, band_height: 0.1744, band_r: 0.102, color_b: 0.609, color_g: 0.576, color_r: 0.625, handle: 1, handle_radius: 0.0299, handle_thickness: 0.0053, height: 0.105, print: 3, radius: 0.0421, taper: 0, wall: 0.0046}
  - id: mug_12
    class: mug
    support: desk05
    seed: 935942677
    pose: {xyz: [7.1827, 3.5841, 0.7562], rpy: [0, 0, 1.6645]}
    params: {band: 0, band_b: 0.057, band_center: 0.4557, band_g: 0.699, band_height: 0.1076, band_r: 0.918, color_b: 0.276, color_g: 0.529, color_r: 0.16, handle: 1, handle_radius: 0.0221, handle_thickness: 0.0067, height: 0.1079, print: 3, radius: 0.0364, taper: 0.2925, wall: 0.0063}
  - id: stapler_05
    class: stapler
    support: desk06
    seed: 3765747897
    pose: {xyz: [6.0647, -3.598, 0.7533], rpy: [0, 0, -0.3762]}
    params: {color_b: 0.648, color_g: 0.239, color_r: 0.073, height: 0.0562, length: 0.1519, open: 0, open_angle: 0.7521, width: 0.0471}
  - id: mug_13
    class: mug
    support: desk07
    seed: 3612300728
    pose: {xyz: [7.2496, -2.5811, 0.7515], rpy: [0, 0, -0.2172]}
    params: {band: 1, band_b: 0.131, band_center: 0.4566, band_g: 0.125, band_height: 0.1905, band_r: 0.065, color_b: 0.115, color_g: 0.074, color_r: 0.113, handle: 1, handle_radius: 0.0241, handle_thickness: 0.0065, height: 0.0861, print: 3, radius: 0.0396, taper: 0, wall: 0.0061}
  - id: paper_cup_04
    class: paper_cup
    support: desk00
    seed: 2907982056
    pose: {xyz: [2.5248, 5.5809, 0.7479], rpy: [0, 0, -2.7054]}
    params: {band: 0, band_b: 0.121, band_g: 0.12, band_r: 0.09, color_b: 0.86, color_g: 0.962, color_r: 0.954, height: 0.0972, lid: 0, radius_bottom: 0.0235, radius_top: 0.043}
  - id: paper_cup_05
    class: paper_cup
    support: desk01
    seed: 486864201
    pose: {xyz: [3.417, 3.457, 0.7429], rpy: [0, 0, 3.0933]}
    params: {band: 0, band_b: 0.124, band_g: 0.13, band_r: 0.055, color_b: 0.874, color_g: 0.915, color_r: 0.954, height: 0.1195, lid: 0, radius_bottom: 0.0298, radius_top: 0.0433}
  - id: mug_14
    class: mug
    support: desk02
    seed: 3108407456
    pose: {xyz: [1.789, -3.2934, 0.7304], rpy: [0, 0, 2.0184]}
    params: {band: 0, band_b: 0.137, band_center: 0.3025, band_g: 0.05, band_height: 0.2073, band_r: 0.779, color_b: 0.218, color_g: 0.786, color_r: 0.952, handle: 1, handle_radius: 0.0263, handle_thickness: 0.008, height: 0.1139, print: 3, radius: 0.0459, taper: 0.0858, wall: 0.0061}
  - id: mug_15
    class: mug
    support: desk03
    seed: 1538598487
    pose: {xyz: [3.2631, -1.6405, 0.7272], rpy: [0, 0, -3.0297]}
    params: {band: 0, band_b: 0.072, band_center: 0.54, band_g: 0.053, band_height: 0.1999, band_r: 0.113, color_b: 0.088, color_g: 0.054, color_r: 0.751, handle: 1, handle_radius: 0.0233, handle_thickness: 0.0087, height: 0.0907, print: 1, radius: 0.0378, taper: 0.1783, wall: 0.0054}
  - id: mug_16
    class: mug
    support: desk04
    seed: 2211514018
    pose: {xyz: [5.4087, 5.5109, 0.7326], rpy: [0, 0, -1.9775]}
    params: {band: 0, band_b: 0.084, band_center: 0.447, band_g: 0.117, band_height: 0.1542, band_r: 0.797, color_b: 0.123, color_g: 0.088, color_r: 0.077, handle: 1, handle_radius: 0.0237, handle_thickness: 0.0087, height: 0.1128, print: 3, radius: 0.0388, taper: 0.1685, wall: 0.0045}
  - id: mug_17
    class: mug
    support: desk05
    seed: 525918519
    pose: {xyz: [7.5876, 4.2332, 0.7562], rpy: [0, 0, 3.0446]}
    params: {band: 0, band_b: 0.145, band_center: 0.4892, band_g: 0.091, band_height: 0.2305, band_r: 0.802, color_b: 0.616, color_g: 0.638, color_r: 0.579, handle: 1, handle_radius: 0.0334, handle_thickness: 0.0081, height: 0.0921, print: 0, radius: 0.0358, taper: 0.1206, wall: 0.0055}
  - id: paper_cup_06
    class: paper_cup
    support: desk06
    seed: 3902018508
    pose: {xyz: [5.9382, -3.2948, 0.7533], rpy: [0, 0, -2.1448]}
    params: {band: 1, band_b: 0.072, band_g: 0.697, band_r: 0.896, color_b: 0.886, color_g: 0.909, color_r: 0.943, height: 0.0981, lid: 0, radius_bottom: 0.0274, radius_top: 0.0448}
  - id: mug_18
    class: mug
    support: desk07
    seed: 3202191167
    pose: {xyz: [7.549, -3.1926, 0.7515], rpy: [0, 0, -0.8109]}
    params: {band: 1, band_b: 0.112, band_center: 0.5466, band_g: 0.065, band_height: 0.2218, band_r: 0.756, color_b: 0.198, color_g: 0.761, color_r: 0.99, handle: 1, handle_radius: 0.0285, handle_thickness: 0.0069, height: 0.0851, print: 1, radius: 0.0422, taper: 0.0909, wall: 0.0047}
  - id: mug_19
    class: mug
    support: desk00
    seed: 1613843915
    pose: {xyz: [1.6787, 5.5775, 0.7479], rpy: [0, 0, -1.8799]}
    params: {band: 0, band_b: 0.078, band_center: 0.4911, band_g: 0.733, band_height: 0.1024, band_r: 0.893, color_b: 0.582, color_g: 0.502, color_r: 0.858, handle: 1, handle_radius: 0.0274, handle_thickness: 0.0069, height: 0.1009, print: 1, radius: 0.0411, taper: 0, wall: 0.004}
  - id: mug_20
    class: mug
    support: desk01
    seed: 1252170896
    pose: {xyz: [3.2769, 4.5835, 0.7429], rpy: [0, 0, -2.5162]}
    params: {band: 0, band_b: 0.134, band_center: 0.5406, band_g: 0.085, band_height: 0.1913, band_r: 0.127, color_b: 0.215, color_g: 0.784, color_r: 0.983, handle: 1, handle_radius: 0.0312, handle_thickness: 0.0062, height: 0.1098, print: 2, radius: 0.035, taper: 0.2344, wall: 0.0041}
  - id: mug_21
    class: mug
    support: desk02
    seed: 3664351984
    pose: {xyz: [1.0939, -3.5245, 0.7304], rpy: [0, 0, 1.5584]}
    params: {band: 1, band_b: 0.762, band_center: 0.3289, band_g: 0.262, band_height: 0.1315, band_r: 0.092, color_b: 0.165, color_g: 0.794, color_r: 0.947, handle: 1, handle_radius: 0.0327, handle_thickness: 0.0061, height: 0.0935, print: 1, radius: 0.0393, taper: 0.2181, wall: 0.005}
  - id: mug_22
    class: mug
    support: desk03
    seed: 2460871906
    pose: {xyz: [3.3986, -2.3814, 0.7272], rpy: [0, 0, 1.9286]}
    params: {band: 0, band_b: 0.145, band_center: 0.6896, band_g: 0.136, band_height: 0.1778, band_r: 0.078, color_b: 0.076, color_g: 0.074, color_r: 0.13, handle: 1, handle_radius: 0.0339, handle_thickness: 0.0053, height: 0.0871, print: 3, radius: 0.044, taper: 0.0825, wall: 0.0062}
  - id: paper_cup_07
    class: paper_cup
    support: desk04
    seed: 3450989048
    pose: {xyz: [6.0714, 5.4804, 0.7326], rpy: [0, 0, -0.3452]}
    params: {band: 1, band_b: 0.061, band_g: 0.702, band_r: 0.948, color_b: 0.944, color_g: 0.936, color_r: 0.941, height: 0.0959, lid: 0, radius_bottom: 0.0225, radius_top: 0.037}
  - id: mug_23
    class: mug
    support: desk05
    seed: 3964741550
    pose: {xyz: [7.6862, 3.4574, 0.7562], rpy: [0, 0, 2.7738]}
    params: {band: 0, band_b: 0.763, band_center: 0.6141, band_g: 0.253, band_height: 0.1781, band_r: 0.054, color_b: 0.587, color_g: 0.469, color_r: 0.865, handle: 1, handle_radius: 0.0296, handle_thickness: 0.0084, height: 0.0885, print: 2, radius: 0.0422, taper: 0.1336, wall: 0.0051}
  - id: paper_cup_08
    class: paper_cup
    support: desk06
    seed: 1329253619
    pose: {xyz: [6.0193, -3.7028, 0.7533], rpy: [0, 0, 0.4801]}
    params: {band: 0, band_b: 0.063, band_g: 0.672, band_r: 0.921, color_b: 0.888, color_g: 0.956, color_r: 0.96, height: 0.1159, lid: 0, radius_bottom: 0.0287, radius_top: 0.0392}
  - id: mug_24
    class: mug
    support: desk07
    seed: 2870917554
    pose: {xyz: [7.7655, -2.9879, 0.7515], rpy: [0, 0, -0.9248]}
    params: {band: 1, band_b: 0.141, band_center: 0.6073, band_g: 0.139, band_height: 0.2173, band_r: 0.093, color_b: 0.219, color_g: 0.323, color_r: 0.537, handle: 1, handle_radius: 0.0298, handle_thickness: 0.0057, height: 0.0882, print: 3, radius: 0.0378, taper: 0.1168, wall: 0.004}
  - id: paper_cup_09
    class: paper_cup
    support: desk00
    seed: 2158931817
    pose: {xyz: [2.391, 5.5379, 0.7479], rpy: [0, 0, -1.0677]}
    params: {band: 1, band_b: 0.18, band_g: 0.58, band_r: 0.083, color_b: 0.634, color_g: 0.786, color_r: 0.875, height: 0.0954, lid: 1, radius_bottom: 0.0249, radius_top: 0.0371}
  - id: phone_00
    class: phone
    support: desk00
    seed: 4128768383
    pose: {xyz: [2.8259, 5.4249, 0.7479], rpy: [0, 0, 0.3812]}
    params: {color_b: 0.081, color_g: 0.124, color_r: 0.103, length: 0.1528, thickness: 0.0085, width: 0.0755}
  - id: glass_00
    class: glass
    support: desk00
    seed: 3443335796
    pose: {xyz: [2.7971, 5.6769, 0.7479], rpy: [0, 0, 0.0087]}
    params: {height: 0.1154, radius: 0.0341, taper: 0.105}
  - id: tape_dispenser_00
    class: tape_dispenser
    support: desk00
    seed: 1393380109
    pose: {xyz: [1.7402, 5.843, 0.7479], rpy: [0, 0, -1.7283]}
    params: {color_b: 0.686, color_g: 0.329, color_r: 0.162, height: 0.0718, length: 0.1575, width: 0.0682}
  - id: phone_01
    class: phone
    support: desk00
    seed: 2223075595
    pose: {xyz: [2.4872, 5.786, 0.7479], rpy: [0, 0, -2.6144]}
    params: {color_b: 0.105, color_g: 0.088, color_r: 0.059, length: 0.1567, thickness: 0.0087, width: 0.0757}
  - id: bottle_00
    class: bottle
    support: desk01
    seed: 1429329055
    pose: {xyz: [3.5081, 3.8173, 0.7429], rpy: [0, 0, 0.7598]}
    params: {cap_b: 0.619, cap_g: 0.168, cap_r: 0.542, color_b: 0.349, color_g: 0.572, color_r: 0.215, height: 0.2, neck_radius: 0.0155, radius: 0.0345}
  - id: bottle_01
    class: bottle
    support: desk01
    seed: 1887527263
    pose: {xyz: [3.5549, 4.5281, 0.7429], rpy: [0, 0, -1.4787]}
    params: {cap_b: 0.069, cap_g: 0.064, cap_r: 0.146, color_b: 0.288, color_g: 0.571, color_r: 0.19, height: 0.2195, neck_radius: 0.0148, radius: 0.0371}
  - id: glass_01
    class: glass
    support: desk01
    seed: 355724345
    pose: {xyz: [3.7427, 3.6316, 0.7429], rpy: [0, 0, -0.2278]}
    params: {height: 0.129, radius: 0.0395, taper: 0.003}
  - id: glass_02
    class: glass
    support: desk01
    seed: 3622455356
    pose: {xyz: [3.3097, 3.8122, 0.7429], rpy: [0, 0, 1.1059]}
    params: {height: 0.1161, radius: 0.0394, taper: 0.2108}
  - id: glass_03
    class: glass
    support: desk02
    seed: 3811621750
    pose: {xyz: [0.5729, -3.4591, 0.7304], rpy: [0, 0, 0.3037]}
    params: {height: 0.1197, radius: 0.0321, taper: 0.1036}
  - id: tape_dispenser_01
    class: tape_dispenser
    support: desk02
    seed: 1263437910
    pose: {xyz: [0.4627, -3.5812, 0.7304], rpy: [0, 0, 1.5122]}
    params: {color_b: 0.722, color_g: 0.257, color_r: 0.219, height: 0.0637, length: 0.1592, width: 0.0669}
  - id: bottle_02
    class: bottle
    support: desk02
    seed: 1663036581
    pose: {xyz: [1.6321, -3.6912, 0.7304], rpy: [0, 0, 1.5365]}
    params: {cap_b: 0.12, cap_g: 0.108, cap_r: 0.789, color_b: 0.891, color_g: 0.889, color_r: 0.889, height: 0.2514, neck_radius: 0.0111, radius: 0.0353}
  - id: tape_dispenser_02
    class: tape_dispenser
    support: desk02
    seed: 3479276839
    pose: {xyz: [0.8778, -3.5597, 0.7304], rpy: [0, 0, -2.1771]}
    params: {color_b: 0.723, color_g: 0.252, color_r: 0.205, height: 0.0661, length: 0.1335, width: 0.0671}
  - id: book_00
    class: book
    support: desk03
    seed: 4115088877
    pose: {xyz: [3.8238, -2.5652, 0.7272], rpy: [0, 0, -0.9387]}
    params: {color_b: 0.111, color_g: 0.123, color_r: 0.841, size_x: 0.1925, size_y: 0.2586, size_z: 0.0433}
  - id: can_00
    class: can
    support: desk03
    seed: 296770638
    pose: {xyz: [3.2587, -2.4504, 0.7272], rpy: [0, 0, -1.0386]}
    params: {color_b: 0.222, color_g: 0.625, color_r: 0.05, height: 0.1235, radius: 0.0325}
  - id: book_01
    class: book
    support: desk03
    seed: 3395094868
    pose: {xyz: [3.8006, -1.4982, 0.7272], rpy: [0, 0, 0.2586]}
    params: {color_b: 0.613, color_g: 0.202, color_r: 0.541, size_x: 0.2108, size_y: 0.2839, size_z: 0.0191}
  - id: bottle_03
    class: bottle
    support: desk03
    seed: 4251241337
    pose: {xyz: [3.4299, -2.2484, 0.7272], rpy: [0, 0, 1.623]}
    params: {cap_b: 0.642, cap_g: 0.225, cap_r: 0.52, color_b: 0.809, color_g: 0.538, color_r: 0.209, height: 0.2542, neck_radius: 0.0154, radius: 0.0309}
  - id: can_01
    class: can
    support: desk04
    seed: 1625688039
    pose: {xyz: [6.4715, 5.857, 0.7326], rpy: [0, 0, -2.8399]}
    params: {color_b: 0.179, color_g: 0.593, color_r: 0.106, height: 0.1146, radius: 0.0323}
  - id: glass_04
    class: glass
    support: desk04
    seed: 94240350
    pose: {xyz: [6.0853, 5.1859, 0.7326], rpy: [0, 0, 2.1131]}
    params: {height: 0.1146, radius: 0.0309, taper: 0.1404}
  - id: glass_05
    class: glass
    support: desk04
    seed: 3004906787
    pose: {xyz: [5.6053, 5.8665, 0.7326], rpy: [0, 0, 2.0573]}
    params: {height: 0.1197, radius: 0.0326, taper: 0.2434}
  - id: box_00
    class: box
    support: desk04
    seed: 2022703575
    pose: {xyz: [6.6591, 5.5525, 0.7326], rpy: [0, 0, -1.5509]}
    params: {color_b: 0.797, color_g: 0.878, color_r: 0.88, size_x: 0.0886, size_y: 0.1208, size_z: 0.1868}
  - id: bottle_04
    class: bottle
    support: desk05
    seed: 3661781433
    pose: {xyz: [7.4565, 4.126, 0.7562], rpy: [0, 0, 2.2473]}
    params: {cap_b: 0.134, cap_g: 0.106, cap_r: 0.831, color_b: 0.823, color_g: 0.866, color_r: 0.846, height: 0.2288, neck_radius: 0.012, radius: 0.034}
  - id: glass_06
    class: glass
    support: desk05
    seed: 2968662704
    pose: {xyz: [7.3819, 4.7017, 0.7562], rpy: [0, 0, 1.9189]}
    params: {height: 0.1193, radius: 0.0386, taper: 0.0102}
  - id: box_01
    class: box
    support: desk05
    seed: 3260395832
    pose: {xyz: [7.6924, 4.5638, 0.7562], rpy: [0, 0, 2.6383]}
    params: {color_b: 0.373, color_g: 0.314, color_r: 0.274, size_x: 0.2882, size_y: 0.2095, size_z: 0.0869}
  - id: glass_07
    class: glass
    support: desk05
    seed: 1049683588
    pose: {xyz: [7.438, 4.3969, 0.7562], rpy: [0, 0, -0.0964]}
    params: {height: 0.1117, radius: 0.0374, taper: 0.1883}
  - id: bottle_05
    class: bottle
    support: desk06
    seed: 1701162498
    pose: {xyz: [6.7556, -3.3838, 0.7533], rpy: [0, 0, 3.0944]}
    params: {cap_b: 0.804, cap_g: 0.278, cap_r: 0.118, color_b: 0.276, color_g: 0.639, color_r: 0.21, height: 0.2538, neck_radius: 0.0136, radius: 0.0335}
  - id: tape_dispenser_03
    class: tape_dispenser
    support: desk06
    seed: 3286736702
    pose: {xyz: [6.8111, -3.8645, 0.7533], rpy: [0, 0, 1.9867]}
    params: {color_b: 0.136, color_g: 0.095, color_r: 0.071, height: 0.0796, length: 0.1516, width: 0.0676}
  - id: bottle_06
    class: bottle
    support: desk06
    seed: 4106063572
    pose: {xyz: [5.7866, -3.4412, 0.7533], rpy: [0, 0, -1.7216]}
    params: {cap_b: 0.085, cap_g: 0.076, cap_r: 0.795, color_b: 0.291, color_g: 0.584, color_r: 0.212, height: 0.2138, neck_radius: 0.0118, radius: 0.0375}
  - id: tape_dispenser_04
    class: tape_dispenser
    support: desk06
    seed: 310826353
    pose: {xyz: [6.11, -3.4035, 0.7533], rpy: [0, 0, 0.0372]}
    params: {color_b: 0.238, color_g: 0.214, color_r: 0.746, height: 0.0616, length: 0.14, width: 0.0601}
  - id: tape_dispenser_05
    class: tape_dispenser
    support: desk07
    seed: 1410343849
    pose: {xyz: [7.8552, -2.8928, 0.7515], rpy: [0, 0, 1.2681]}
    params: {color_b: 0.726, color_g: 0.287, color_r: 0.162, height: 0.0638, length: 0.1552, width: 0.0653}
  - id: glass_08
    class: glass
    support: desk07
    seed: 1787252928
    pose: {xyz: [7.5553, -1.9789, 0.7515], rpy: [0, 0, 1.3063]}
    params: {height: 0.1238, radius: 0.037, taper: 0.0174}
  - id: glass_09
    class: glass
    support: desk07
    seed: 883376583
    pose: {xyz: [7.6386, -1.8437, 0.7515], rpy: [0, 0, -1.5739]}
    params: {height: 0.1131, radius: 0.0325, taper: 0.1924}
  - id: bottle_07
    class: bottle
    support: desk07
    seed: 3790820975
    pose: {xyz: [7.2338, -2.1728, 0.7515], rpy: [0, 0, -0.0172]}
    params: {cap_b: 0.133, cap_g: 0.053, cap_r: 0.075, color_b: 0.318, color_g: 0.576, color_r: 0.183, height: 0.2249, neck_radius: 0.0151, radius: 0.0317}
  - id: poster_00
    class: poster
    support: north_outer
    seed: 1873235592
    pose: {xyz: [2.4976, 5.937, 1.3073], rpy: [0, 0, -1.5708]}
    params: {height: 0.5447, picture: 1, width: 0.3002}
  - id: poster_01
    class: poster
    support: corridor_north
    seed: 4058760608
    pose: {xyz: [2.5612, 2.063, 1.2383], rpy: [0, 0, 1.5708]}
    params: {height: 0.8232, picture: 2, width: 0.6456}
  - id: poster_02
    class: poster
    support: south_outer
    seed: 2158363063
    pose: {xyz: [1.3172, -3.937, 1.2007], rpy: [0, 0, 1.5708]}
    params: {height: 0.798, picture: 1, width: 0.5497}
  - id: poster_03
    class: poster
    support: corridor_south
    seed: 357208542
    pose: {xyz: [2.1803, -0.063, 1.1595], rpy: [0, 0, -1.5708]}
    params: {height: 0.5396, picture: 3, width: 0.3991}
  - id: poster_04
    class: poster
    support: north_outer
    seed: 3146464918
    pose: {xyz: [6.321, 5.937, 1.2529], rpy: [0, 0, -1.5708]}
    params: {height: 0.8466, picture: 1, width: 0.5353}
  - id: poster_05
    class: poster
    support: corridor_north
    seed: 431130651
    pose: {xyz: [5.7869, 2.063, 1.3388], rpy: [0, 0, 1.5708]}
    params: {height: 0.7339, picture: 1, width: 0.3192}
  - id: poster_06
    class: poster
    support: south_outer
    seed: 811859431
    pose: {xyz: [6.232, -3.937, 1.2286], rpy: [0, 0, 1.5708]}
    params: {height: 0.7809, picture: 2, width: 0.4432}
  - id: poster_07
    class: poster
    support: corridor_south
    seed: 3804469545
    pose: {xyz: [6.7345, -0.063, 1.2242], rpy: [0, 0, -1.5708]}
    params: {height: 0.6763, picture: 2, width: 0.4368}
ambient: {color: [1, 1, 1], intensity: 0.12}
lights:
  - {id: ceiling_light00, kind: area, position: [2, 4, 2.5700000000000003], color: [1, 0.97, 0.9], intensity: 10, u: [0.3, 0, 0], v: [0, -0.3, 0]}
  - {id: window00, kind: window, position: [2, 5.92, 1.6], color: [0.85, 0.9, 1], intensity: 2.5, u: [0.6, 0, 0], v: [0, 0, 0.5]}
  - {id: ceiling_light01, kind: area, position: [2, -2, 2.5700000000000003], color: [1, 0.97, 0.9], intensity: 10, u: [0.3, 0, 0], v: [0, -0.3, 0]}
  - {id: window01, kind: window, position: [2, -3.92, 1.6], color: [0.85, 0.9, 1], intensity: 2.5, u: [-0.6, 0, 0], v: [0, 0, 0.5]}
  - {id: ceiling_light02, kind: area, position: [6, 4, 2.5700000000000003], color: [1, 0.97, 0.9], intensity: 10, u: [0.3, 0, 0], v: [0, -0.3, 0]}
  - {id: window02, kind: window, position: [6, 5.92, 1.6], color: [0.85, 0.9, 1], intensity: 2.5, u: [0.6, 0, 0], v: [0, 0, 0.5]}
  - {id: ceiling_light03, kind: area, position: [6, -2, 2.5700000000000003], color: [1, 0.97, 0.9], intensity: 10, u: [0.3, 0, 0], v: [0, -0.3, 0]}
  - {id: window03, kind: window, position: [6, -3.92, 1.6], color: [0.85, 0.9, 1], intensity: 2.5, u: [-0.6, 0, 0], v: [0, 0, 0.5]}
  - {id: corridor_light00, kind: point, position: [1.5, 1, 2.4], color: [1, 0.95, 0.85], intensity: 1.6, radius: 0.05}
  - {id: corridor_light01, kind: point, position: [4.5, 1, 2.4], color: [1, 0.95, 0.85], intensity: 1.6, radius: 0.05}
  - {id: corridor_light02, kind: point, position: [7.5, 1, 2.4], color: [1, 0.95, 0.85], intensity: 1.6, radius: 0.05}
annotations:
  doors:
    - {door: door00, approach: [0.9252, 1.15, 1.5708], push_side: negative}
    - {door: door01, approach: [0.7164, 0.85, -1.5708], push_side: positive}
    - {door: door02, approach: [4.9324, 1.15, 1.5708], push_side: negative}
    - {door: door03, approach: [4.7407, 0.85, -1.5708], push_side: positive}
  desks:
    - {desk: desk00, top_height: 0.7479, scan_poses: [[2.2282, 4.556, 1.5708]]}
    - {desk: desk01, top_height: 0.7429, scan_poses: [[2.5068, 4.0345, 0]]}
    - {desk: desk02, top_height: 0.7304, scan_poses: [[1.2052, -2.483, -1.5708], [1.5552, -2.483, -1.5708], [0.8552, -2.483, -1.5708]]}
    - {desk: desk03, top_height: 0.7272, scan_poses: [[2.5472, -2.0082, 0]]}
    - {desk: desk04, top_height: 0.7326, scan_poses: [[6.0842, 4.5014, 1.5708], [5.7342, 4.5014, 1.5708], [6.4342, 4.5014, 1.5708]]}
    - {desk: desk05, top_height: 0.7562, scan_poses: [[6.5002, 4.0961, 0], [6.5002, 4.4461, 0], [6.5002, 3.7461, 0]]}
    - {desk: desk06, top_height: 0.7533, scan_poses: [[6.2484, -2.518, -1.5708], [6.5984, -2.5179, -1.5708], [5.8984, -2.518, -1.5708]]}
    - {desk: desk07, top_height: 0.7515, scan_poses: [[6.5572, -2.4792, 0], [6.5572, -2.1292, 0], [6.5571, -2.8292, 0]]}
