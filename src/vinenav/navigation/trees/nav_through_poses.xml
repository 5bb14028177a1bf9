<?xml version="1.0"?>
<!--
  NavBT (thesis §3.2.3, Fig. 3.5): Nav2 Humble "navigate through poses with
  replanning and recovery", with controller/planner selectors, and IsStuck +
  DriveOnHeading as the fifth recovery of the round robin: when the robot has not
  left a 0.5 m circle for 10 s, it tries to drive 0.3 m straight ahead.
  PrunePassedGoals drops the goals the robot passed on every tick (20 Hz), not only
  when the RateController replans (every 3 s): a replan from the robot through a goal
  it passed 0.8 m away sent it back along the end-row circle (loops at 0.5 m/s,
  chattering at 1.0 m/s; docs/decisions.md, "Headland turns at any speed").
-->
<root BTCPP_format="4" main_tree_to_execute="NavigateThroughPoses">
  <BehaviorTree ID="NavigateThroughPoses">
    <RecoveryNode number_of_retries="6" name="NavigateRecovery">
      <PipelineSequence name="NavigateWithReplanning">
        <ControllerSelector selected_controller="{selected_controller}" default_controller="FollowPath" topic_name="controller_selector"/>
        <PlannerSelector selected_planner="{selected_planner}" default_planner="GridBased" topic_name="planner_selector"/>
        <RemovePassedGoals name="PrunePassedGoals" input_goals="{goals}" output_goals="{goals}" radius="0.7"/>
        <RateController hz="0.333">
          <RecoveryNode number_of_retries="1" name="ComputePathThroughPoses">
            <ReactiveSequence>
              <RemovePassedGoals input_goals="{goals}" output_goals="{goals}" radius="0.7"/>
              <ComputePathThroughPoses goals="{goals}" path="{path}" planner_id="{selected_planner}"/>
            </ReactiveSequence>
            <ClearEntireCostmap name="ClearGlobalCostmap-Context" service_name="global_costmap/clear_entirely_global_costmap"/>
          </RecoveryNode>
        </RateController>
        <RecoveryNode number_of_retries="1" name="FollowPath">
          <FollowPath path="{path}" controller_id="{selected_controller}"/>
          <ClearEntireCostmap name="ClearLocalCostmap-Context" service_name="local_costmap/clear_entirely_local_costmap"/>
        </RecoveryNode>
      </PipelineSequence>
      <ReactiveFallback name="RecoveryFallback">
        <GoalUpdated/>
        <RoundRobin name="RecoveryActions">
          <Sequence name="ClearingActions">
            <ClearEntireCostmap name="ClearLocalCostmap-Subtree" service_name="local_costmap/clear_entirely_local_costmap"/>
            <ClearEntireCostmap name="ClearGlobalCostmap-Subtree" service_name="global_costmap/clear_entirely_global_costmap"/>
          </Sequence>
          <Spin spin_dist="1.57"/>
          <Wait wait_duration="5"/>
          <BackUp backup_dist="0.30" backup_speed="0.05"/>
          <Sequence name="UnstuckActions">
            <IsStuck/>
            <DriveOnHeading dist_to_travel="0.3" speed="0.1"/>
          </Sequence>
        </RoundRobin>
      </ReactiveFallback>
    </RecoveryNode>
  </BehaviorTree>
</root>
