<!-- dynval test file (hand-written): an <include> of a file inside this folder (parts/pendulum_body.xml): allowed.
     The included file holds a one-hinge pendulum body (see its header). nq = nv = 1. -->
<mujoco model="include_inside">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <include file="parts/pendulum_body.xml"/>
</mujoco>
