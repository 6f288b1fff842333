from setuptools import setup

package_name = "f2f_track_ros"

setup(
    name=package_name,
    version="0.1.0",
    packages=[package_name],
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{package_name}"]),
        (f"share/{package_name}", ["package.xml"]),
        (f"share/{package_name}/launch", ["launch/f2f_track.launch.py"]),
        (f"share/{package_name}/config", ["config/f2f_track.yaml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    description="ROS 2 node of f2f_track",
    license="BSD-3-Clause",
    entry_points={"console_scripts": [f"f2f_track_node = {package_name}.node:main"]},
)
