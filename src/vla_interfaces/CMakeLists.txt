cmake_minimum_required(VERSION 3.16)
project(vla_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Source.msg"
  "msg/SourceStatus.msg"
  "msg/PointingSample.msg"
  "msg/PointingCommand.msg"
  "msg/DriveCommand.msg"
  "msg/DriveEnable.msg"
  "msg/AxisSensors.msg"
  "msg/AxisStatus.msg"
  "msg/AntennaStatus.msg"
  "msg/LocalCommand.msg"
  "msg/PlantTruth.msg"
  "msg/GreeReading.msg"
  "msg/PointingObservation.msg"
  "msg/ArrayAntenna.msg"
  "msg/ArrayStatus.msg"
  "msg/Anemometer.msg"
  "srv/SetSource.srv"
  "srv/SetMode.srv"
  "srv/SetOverride.srv"
  "srv/CommandAuthority.srv"
  "srv/SetSubarraySource.srv"
  "srv/SetStow.srv"
  "srv/SetSubarrayStow.srv"
  DEPENDENCIES std_msgs builtin_interfaces
)

# The PyPI ROS 2 wheels export imported targets whose INTERFACE_INCLUDE_DIRECTORIES name
# the wheel builder's Python include directory (/opt/python/...), which does not exist
# here. Drop non-existent entries so the generated targets configure; on a full ROS
# install every entry exists and this is a no-op.
function(vla_drop_missing_include_dirs)
  get_property(_targets DIRECTORY PROPERTY IMPORTED_TARGETS)
  foreach(_subdir_target ${_targets})
    get_target_property(_dirs ${_subdir_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(_dirs)
      set(_kept "")
      foreach(_dir ${_dirs})
        if(EXISTS "${_dir}" OR _dir MATCHES "^\\$<")
          list(APPEND _kept "${_dir}")
        endif()
      endforeach()
      set_target_properties(${_subdir_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
    endif()
  endforeach()
endfunction()
vla_drop_missing_include_dirs()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
