<!-- dynval test file (hand-written), broken on purpose: an <include> outside this file's folder. It includes
     ../parts/pendulum_body.xml, a valid fragment, so MuJoCo 4.1 itself compiles this file (measured: it follows
     any path): dynval must refuse it in one line naming the file and the <include>, before MuJoCo opens it. -->
<mujoco model="include_outside">
  <compiler angle="radian" autolimits="true"/>
  <include file="../parts/pendulum_body.xml"/>
</mujoco>
