<?xml version="1.0" encoding="UTF-8"?>
<!--
  Baseline (GNSS-dependent) MainBT (thesis §3.3.1, Fig. 3.8-3.10), ticked at 10 Hz (§4.2.2).
  Localization in `map` (GNSS fused). Row lines and goals in `row`: a copy of
  map -> base_link taken at start and at each row entry, so the rows run along its x
  axis at any heading of the field (y = m·x + q cannot hold a north-south row in
  `map`; docs/decisions.md, "Row lines at any heading"). End of row:
  GPSCheckerNodeAction on the row waypoints (the YAML of `vinenav world waypoints`,
  or the mission's in-memory list).

  Blackboard keys set by the mission before the first tick:
    inrow (bool)          navigation mode: true = in-row, false = end-row
    clustering (bool)     Enable Clustering
    gps_check (bool)      GPS navigation-state detection enabled
    first_tf (bool)       compute the `row` frame on the first tick
    goal_reached (bool)   the end-row trajectory's last goal was reached
    row_ends (int)        end waypoints reached so far (written by GPSCheckerNodeAction)
    geofence_headland_m (float) growth of the waypoints' outline that makes the geofence
-->
<root BTCPP_format="4" main_tree_to_execute="MainGnss">
  <BehaviorTree ID="MainGnss">
    <PipelineSequence name="Root">
      <RosTopicCondition name="EndOfMission" topic_name="/end_of_mission" expected="false"/>
      <Fallback name="GPSCheck">
        <BlackboardBoolCondition name="IsGPSCheckDisabled" key="{gps_check}" expected="false"/>
        <GPSCheckerNodeAction name="GPSChecker" waypoints_file="" threshold_m="0.3"
                              start_threshold_m="1.5" pass_radius_m="1.0"
                              inrow="{inrow}" row_ends="{row_ends}"/>
      </Fallback>
      <Fallback name="FirstRowFrame">
        <Sequence name="ComputeFirstRowFrame">
          <BlackboardBoolCondition name="IsFirstTF" key="{first_tf}"/>
          <FixedFramePubNodeAction name="ComputeRowFrame" parent_frame="map" child_frame="base_link"
                                   frame_id="row" update="true" transform="{row_transform}"/>
          <setBlackboardBoolAction name="DisableFirstTF" key="{first_tf}" value="false"/>
        </Sequence>
        <FixedFramePubNodeAction name="PublishRowFrame" parent_frame="map" child_frame="base_link"
                                 frame_id="row" update="false" transform="{row_transform}"
                                 follow="{inrow}" max_heading_deg="60"/>
      </Fallback>
      <!-- Safety layer (issue 12; docs/decisions.md "A robot that never runs away"): the GNSS geofence -->
      <InsideGeofenceCondition name="Geofence" waypoints_file="" headland_m="{geofence_headland_m}"
                               margin_m="0.1" reaction_s="0.5" max_sigma_m="0.1" max_age_s="1.0"/>
      <ClusteringNodeAction name="Clustering" enable="{clustering}" frame_id="row"/>
      <ReactiveFallback name="Nav">
        <SubTree ID="InRow" _autoremap="true"/>
        <SubTree ID="EndRow" _autoremap="true"/>
      </ReactiveFallback>
    </PipelineSequence>
  </BehaviorTree>

  <!-- Fig. 3.9 -->
  <BehaviorTree ID="InRow">
    <PipelineSequence name="InRow">
      <BlackboardBoolCondition name="IsInrow" key="{inrow}"/>
      <setBlackboardBoolAction name="EnableClustering" key="{clustering}" value="true"/>
      <RowLinesNodeAction name="RowLines" frame_id="row" detect_end="false"/>
      <CustomGoalUpdaterAction name="InRowGoal" inrow="true" frame_id="row" delta_x_m="2.0"
                               goals="{goals}"/>
      <!-- Issue 13 (docs/decisions.md, "In a row the robot waits behind a person"):
           RUNNING while something stands in the row ahead halts the navigation -->
      <ReactiveFallback name="GiveWayOrNav">
        <GiveWayAction name="GiveWay" inrow="{inrow}" frame_id="row" ahead_m="2.5"
                       clearance_m="0.15" max_wait_s="20.0"/>
        <Nav2ClientAction name="InRowNav" goals="{goals}" goal_reached="{goal_reached}"/>
      </ReactiveFallback>
    </PipelineSequence>
  </BehaviorTree>

  <!-- Fig. 3.10 -->
  <BehaviorTree ID="EndRow">
    <PipelineSequence name="EndRow">
      <BlackboardBoolCondition name="IsEndrow" key="{inrow}" expected="false"/>
      <ReactiveFallback name="Endrow">
        <Sequence name="GoalReachedEndrow">
          <BlackboardBoolCondition name="GoalReached" key="{goal_reached}"/>
          <FixedFramePubNodeAction name="UpdateRowFrame" parent_frame="map" child_frame="base_link"
                                   frame_id="row" update="true" transform="{row_transform}"/>
          <setBlackboardBoolAction name="EnableClustering" key="{clustering}" value="true"/>
          <setBlackboardBoolAction name="EnableGPSCheck" key="{gps_check}" value="true"/>
        </Sequence>
        <Sequence name="EndrowNav">
          <setBlackboardBoolAction name="DisableClustering" key="{clustering}" value="false"/>
          <setBlackboardBoolAction name="DisableGPSCheck" key="{gps_check}" value="false"/>
          <CustomGoalUpdaterAction name="EndRowGoals" inrow="false" frame_id="row"
                                   goals_number="6" theta_tot_deg="180" extra_goals="false"
                                   first_turn="auto" row_ends="{row_ends}" goals="{goals}"/>
          <Nav2ClientAction name="EndRowNav" goals="{goals}" goal_reached="{goal_reached}"/>
        </Sequence>
      </ReactiveFallback>
    </PipelineSequence>
  </BehaviorTree>
</root>
