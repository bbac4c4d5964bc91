"""The LAUV graph in real time: ``ros2 launch lauv_bringup lauv.launch.py [law:=dsc] [record:=true]``.

Arguments (``ros2 launch lauv_bringup lauv.launch.py --show-args``): namespace, law, nav_mode,
simulator, use_sim_time, speed_factor, record, output, params_file, rt_priority (SCHED_FIFO of the
sensor-to-actuator chain through a ``chrt -f N`` prefix). The node list and every
node's parameters come from ``lauv_bringup.core.bringup.graph_nodes``, the function that
``lauv up`` and ``lauv run`` use too, so the three start the same graph. The shipped
``config/<node>.yaml`` values are applied as parameters (they hold under any namespace).
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from lauv_bringup.core import bringup
from lauv_msgs_py.core.paths import config_dir


def _graph(context, *args, **kwargs):
    values = {name: LaunchConfiguration(name).perform(context) for name in bringup.LAUNCH_ARGUMENTS}
    opts = bringup.options_from_strings(values)
    return [Node(package=spec.package, executable=spec.executable, name=spec.name,
                 namespace=opts.namespace, parameters=[spec.parameters], output="screen",
                 **({"prefix": " ".join(spec.prefix)} if spec.prefix else {}))
            for spec in bringup.graph_nodes(opts, config_dir())]


def generate_launch_description():
    return LaunchDescription(
        [DeclareLaunchArgument(name, default_value=default, description=text)
         for name, (default, text) in bringup.LAUNCH_ARGUMENTS.items()]
        + [OpaqueFunction(function=_graph)])
