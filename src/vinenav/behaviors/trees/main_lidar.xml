<?xml version="1.0" encoding="UTF-8"?>
<!--
  Position agnostic MainBT (thesis §3.4.1, Fig. 3.12-3.14), ticked at 10 Hz (§4.2.2).
  Navigation frame: `local`, a copy of map -> base_link taken at start and at each row entry.

  Blackboard keys set by the mission before the first tick:
    rows (int)            rows to cover: the start of the end-of-mission down counter
    inrow (bool)          navigation mode: true = in-row, false = end-row
    clustering (bool)     Enable Clustering
    settling (bool)       Settling (true at start: fill the EMA window before moving)
    first_tf (bool)       compute the `local` frame on the first tick
    goal_reached (bool)   the end-row trajectory's last goal was reached
    row_ends (int)        row ends detected so far (written by the down counter)
    rows_done (bool)      false: the robot has not yet driven out to the last row's end
                          (the down counter ends the mission once the last row end is
                          detected and this is true; set by the EndRow subtree's LastRowEnd)
    max_row_length_m (float) farthest in-row distance without an end of row (RowLengthCondition)
    row_length_along_path (bool) that distance along the path driven (true: the field outline
                          gives the rows' lengths) or as the crow flies (RowLengthCondition)
-->
<root BTCPP_format="4" main_tree_to_execute="MainLidar">
  <BehaviorTree ID="MainLidar">
    <PipelineSequence name="Root">
      <RowsDownCounterAction name="EndRowDownCounter" rows="{rows}" inrow="{inrow}"
                             topic_name="/end_of_mission" remaining="{rows_remaining}" row_ends="{row_ends}"
                             last_row_ended="{last_row_ended}" finished="{rows_done}"/>
      <RosTopicCondition name="EndOfMission" topic_name="/end_of_mission" expected="false"/>
      <Fallback name="FirstTF">
        <Sequence name="ComputeFirstTF">
          <BlackboardBoolCondition name="IsFirstTF" key="{first_tf}"/>
          <FixedFramePubNodeAction name="ComputeLocalFrame" parent_frame="map" child_frame="base_link"
                                   frame_id="local" update="true" transform="{local_transform}"/>
          <setBlackboardBoolAction name="DisableFirstTF" key="{first_tf}" value="false"/>
        </Sequence>
        <FixedFramePubNodeAction name="PublishLocalFrame" parent_frame="map" child_frame="base_link"
                                 frame_id="local" update="false" transform="{local_transform}"
                                 follow="{inrow}" max_heading_deg="60"/>
      </Fallback>
      <!-- Safety layer (issue 12; docs/decisions.md "A robot that never runs away"): a lost row stops the robot -->
      <RowInSightCondition name="WallsInSight" inrow="{inrow}" timeout_s="5.0" max_blind_m="2.0"/>
      <RowLengthCondition name="WithinRowLength" inrow="{inrow}" max_row_length_m="{max_row_length_m}"
                          along_path="{row_length_along_path}"/>
      <ClusteringNodeAction name="Clustering" enable="{clustering}" frame_id="local"/>
      <ReactiveFallback name="Settling">
        <BlackboardBoolCondition name="IsNotSettling" key="{settling}" expected="false"/>
        <Delay delay_msec="1500">
          <setBlackboardBoolAction name="SettlingDone" key="{settling}" value="false"/>
        </Delay>
      </ReactiveFallback>
      <ReactiveFallback name="Nav">
        <SubTree ID="InRow" _autoremap="true"/>
        <SubTree ID="EndRow" _autoremap="true"/>
      </ReactiveFallback>
    </PipelineSequence>
  </BehaviorTree>

  <!-- Fig. 3.13 -->
  <BehaviorTree ID="InRow">
    <PipelineSequence name="InRow">
      <BlackboardBoolCondition name="IsInrow" key="{inrow}"/>
      <setBlackboardBoolAction name="EnableClustering" key="{clustering}" value="true"/>
      <RowLinesNodeAction name="RowLines" frame_id="local" detect_end="true" inrow="{inrow}"/>
      <CustomGoalUpdaterAction name="InRowGoal" inrow="true" frame_id="local" delta_x_m="2.0"
                               goals="{goals}"/>
      <!-- Issue 13 (docs/decisions.md, "In a row the robot waits behind a person"):
           RUNNING while something stands in the row ahead halts the navigation -->
      <ReactiveFallback name="GiveWayOrNav">
        <GiveWayAction name="GiveWay" inrow="{inrow}" frame_id="local" ahead_m="2.5"
                       clearance_m="0.15" max_wait_s="20.0"/>
        <Nav2ClientAction name="InRowNav" goals="{goals}" goal_reached="{goal_reached}"/>
      </ReactiveFallback>
    </PipelineSequence>
  </BehaviorTree>

  <!-- Fig. 3.14 -->
  <BehaviorTree ID="EndRow">
    <PipelineSequence name="EndRow">
      <BlackboardBoolCondition name="IsEndrow" key="{inrow}" expected="false"/>
      <ReactiveFallback name="Endrow">
        <!-- The last row's end: no turn follows. The robot drives the turn's first leg
             (just past the end of the walls it sees, 1 m at most) and the mission ends
             there, or where it stands if that goal fails (docs/decisions.md, issue 12). -->
        <Sequence name="LastRowEnd">
          <BlackboardBoolCondition name="IsLastRowEnd" key="{last_row_ended}"/>
          <ForceSuccess name="DriveOutOfRow">
            <Sequence name="RowEndNav">
              <setBlackboardBoolAction name="DisableClustering" key="{clustering}" value="false"/>
              <CustomGoalUpdaterAction name="RowEndGoal" inrow="false" frame_id="local"
                                       last_row="true" exit_distance_m="1.0"
                                       row_ends="{row_ends}" goals="{goals}"/>
              <Nav2ClientAction name="RowEndNav" goals="{goals}" goal_reached="{goal_reached}"/>
            </Sequence>
          </ForceSuccess>
          <setBlackboardBoolAction name="RowsDone" key="{rows_done}" value="true"/>
        </Sequence>
        <Sequence name="EndrowGoalReached">
          <BlackboardBoolCondition name="GoalReached" key="{goal_reached}"/>
          <FixedFramePubNodeAction name="UpdateLocalFrame" parent_frame="map" child_frame="base_link"
                                   frame_id="local" update="true" transform="{local_transform}"/>
          <setBlackboardBoolAction name="EnableClustering" key="{clustering}" value="true"/>
          <setBlackboardBoolAction name="EnableSettling" key="{settling}" value="true"/>
          <setBlackboardBoolAction name="ClearGoalReached" key="{goal_reached}" value="false"/>
          <setBlackboardBoolAction name="SetInrow" key="{inrow}" value="true"/>
        </Sequence>
        <Sequence name="EndrowNav">
          <setBlackboardBoolAction name="DisableClustering" key="{clustering}" value="false"/>
          <CustomGoalUpdaterAction name="EndRowGoals" inrow="false" frame_id="local"
                                   goals_number="6" theta_tot_deg="180" extra_goals="true"
                                   exit_distance_m="1.0" entry_distance_m="1.5"
                                   first_turn="auto" row_ends="{row_ends}" goals="{goals}"/>
          <Nav2ClientAction name="EndRowNav" goals="{goals}" goal_reached="{goal_reached}"/>
        </Sequence>
      </ReactiveFallback>
    </PipelineSequence>
  </BehaviorTree>
</root>
