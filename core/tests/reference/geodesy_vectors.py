"""Reference WGS-84 geodetic -> ECEF vectors for core/tests/geodesy.rs, computed by PROJ (pyproj).

Run: python3 geodesy_vectors.py > geodesy_vectors.txt
Each line: latitude_deg longitude_deg height_m x_m y_m z_m
"""
from pyproj import Transformer

POINTS = [
    (0.0, 0.0, 0.0),
    (90.0, 0.0, 0.0),
    (-90.0, 0.0, 1000.0),
    (56.7431, 60.8027, 300.0),
    (56.2, 61.9, 11000.0),
    (45.0, 45.0, 0.0),
    (-33.8688, 151.2093, 58.0),
    (51.4700, -0.4543, 25.0),
    (64.1265, -21.8174, 15000.0),
    (1.3521, 103.8198, -30.0),
    (-77.8419, 166.6863, 2500.0),
    (37.6213, -122.3790, 4.0),
]

to_ecef = Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)
for lat, lon, h in POINTS:
    x, y, z = to_ecef.transform(lon, lat, h)
    print(f"{lat:.6f} {lon:.6f} {h:.3f} {x:.6f} {y:.6f} {z:.6f}")
