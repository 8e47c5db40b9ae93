:- module(geometry,
          [ pose_classes/2,            % +Part, -Classes
            part_grasps/2,             % +Part, -Grasps
            pickup_grasps/3,           % +Part, +Class, -Grasps
            fixture_poses/6,           % +Part, +Fixture, +Pairs, -PTm, -FTm, -Wo
            fixture_grasps/4,          % +Part, +Fixture, +Pairs, -OkGrasps
            mate_grasps/5,             % +Part, +Mate, +Fixture, +Pairs, -Grasps
            mate_transform/2,          % +Mate, -MateTm
            mate_vector/2,             % +Mate, -Vector
            approach_point/2,          % +Fixture, -Point
            in_pose_class/2,           % +Pose, +Classes
            pose_class_of/3,           % +Part, +Pose, -Class
            same_pose/2,               % +PoseA, +PoseB
            pose_matrix/2,             % +Pose, -Matrix
            placement_pose/6           % +Part, +Class, +X, +Y, +Theta, -Pose
          ]).

/** <module> The geometric constraint predicates, as Prolog predicates

Thin wrappers over the Python predicates of `iras.geometry.predicates`
(Sec. IV, V, VII; Fig. 5), reached through bridge:iras_call/3: argument
checks at the boundary, the tests as semidet predicates, PTm and FTm as
separate arguments. The meaning of each is in `docs/predicates.md`.
Labels are atoms: pose classes (`block_bottom`), grasps (`block_g9`), pose
ids (`tm_block_clamp_fe2e4764f0`, `ftm_block_clamp_84147005bf`), mates
(`peg_in_block_hole`). Contact face pairs are lists of
`PartFace-FixtureFace`. Units: metres, radians; matrices are lists of four
rows, world frame unless said otherwise.
*/

:- use_module(library(error), [must_be/2]).
:- use_module(bridge, [iras_call/3, iras_true/2]).

%!  pose_classes(+Part:atom, -Classes:list(atom)) is det.
%
%   Classes are the stable pose classes of Part, most probable first.
%
%   ```
%   ?- pose_classes(block, Cs).
%   Cs = [block_yneg, block_bottom, block_top, block_xneg].
%   ```
pose_classes(Part, Classes) :-
    must_be(atom, Part),
    iras_call(pose_classes, [Part], Classes).

%!  part_grasps(+Part:atom, -Grasps:list(atom)) is det.
%
%   Grasps are the ids of every grasp of Part, in id order.
part_grasps(Part, Grasps) :-
    must_be(atom, Part),
    iras_call(part_grasps, [Part], Grasps).

%!  pickup_grasps(+Part:atom, +Class:atom, -Grasps:list(atom)) is det.
%
%   Grasps of Part free of the table and the part in stable pose class
%   Class.
%
%   ```
%   ?- pickup_grasps(block, block_bottom, Gs).
%   ```
pickup_grasps(Part, Class, Grasps) :-
    must_be(atom, Part),
    must_be(atom, Class),
    iras_call(pickup_grasps, [Part, Class], Grasps).

%!  fixture_poses(+Part:atom, +Fixture:atom, +Pairs:list, -PTm:atom, -FTm:atom,
%!                -Wo:float) is det.
%
%   PTm and FTm are the pose ids of Part set down in Fixture and fixtured
%   there for the contact face pairs Pairs (`PartFace-FixtureFace`, Sec. V);
%   Wo is its width between the jaws (m).
%
%   ```
%   ?- fixture_poses(block, clamp, [bottom-base, yneg-fixed_jaw], P, F, W).
%   P = tm_block_clamp_fe2e4764f0, F = ftm_block_clamp_84147005bf, W = 0.045.
%   ```
%
%   @error python_error('CoplanarFacePairs', _) for parallel face normals.
fixture_poses(Part, Fixture, Pairs, PTm, FTm, Wo) :-
    must_be(atom, Part),
    must_be(atom, Fixture),
    must_be(list, Pairs),
    iras_call(fixture_poses, [Part, Fixture, Pairs], [PTm, FTm, Wo]).

%!  fixture_grasps(+Part:atom, +Fixture:atom, +Pairs:list, -OkGrasps:list(atom)) is det.
%
%   OkGrasps of Fig. 5: the grasps free of the table and the fixture both
%   when Part is set down (jaws open) and when it is fixtured.
fixture_grasps(Part, Fixture, Pairs, OkGrasps) :-
    must_be(atom, Part),
    must_be(atom, Fixture),
    must_be(list, Pairs),
    iras_call(fixture_grasps, [Part, Fixture, Pairs], OkGrasps).

%!  mate_grasps(+Part:atom, +Mate:atom, +Fixture:atom, +Pairs:list,
%!              -Grasps:list(atom)) is det.
%
%   Grasps of the held Part free of its partner in Mate; Fixture `none`
%   puts the partner alone, otherwise it is fixtured with Pairs.
mate_grasps(Part, Mate, Fixture, Pairs, Grasps) :-
    must_be(atom, Part),
    must_be(atom, Mate),
    must_be(atom, Fixture),
    must_be(list, Pairs),
    iras_call(mate_grasps, [Part, Mate, Fixture, Pairs], Grasps).

%!  mate_transform(+Mate:atom, -MateTm:list) is det.
%
%   MateTm (four rows) is the held part's pose in the other part's frame.
mate_transform(Mate, MateTm) :-
    must_be(atom, Mate),
    iras_call(mate_transform, [Mate], MateTm).

%!  mate_vector(+Mate:atom, -Vector:list(float)) is det.
%
%   Vector is the unit insertion direction of Mate (other part's frame).
mate_vector(Mate, Vector) :-
    must_be(atom, Mate),
    iras_call(mate_vector, [Mate], Vector).

%!  approach_point(+Fixture:atom, -Point:list(float)) is det.
%
%   Point is the world point [X, Y, Z] (m) above Fixture from which the
%   gripper approaches it.
approach_point(Fixture, Point) :-
    must_be(atom, Fixture),
    iras_call(approach_point, [Fixture], Point).

%!  in_pose_class(+Pose, +Classes:list(atom)) is semidet.
%
%   Pose (a pose id or four rows) has the orientation of one of Classes.
in_pose_class(Pose, Classes) :-
    must_be(list, Classes),
    iras_true(in_pose_class, [Pose, Classes]).

%!  pose_class_of(+Part:atom, +Pose, -Class:atom) is det.
%
%   Class is the stable pose class Part rests in at Pose.
%
%   @error python_error('UnknownName', _) when Part rests on no stable face.
pose_class_of(Part, Pose, Class) :-
    must_be(atom, Part),
    iras_call(pose_class_of, [Part, Pose], Class).

%!  same_pose(+PoseA, +PoseB) is semidet.
%
%   The two poses (ids or four rows) are the same within the same-pose
%   tolerances, up to a symmetry of their part.
same_pose(PoseA, PoseB) :-
    iras_true(same_pose, [PoseA, PoseB]).

%!  pose_matrix(+Pose:atom, -Matrix:list) is det.
%
%   Matrix is the world pose (four rows, m) of the pose id Pose.
pose_matrix(Pose, Matrix) :-
    must_be(atom, Pose),
    iras_call(pose_matrix, [Pose], Matrix).

%!  placement_pose(+Part:atom, +Class:atom, +X:number, +Y:number, +Theta:number,
%!                 -Pose:atom) is det.
%
%   Pose is the id of the placement of Part in Class, centre of mass above
%   (X, Y) (m), turned Theta (rad) about the world Z axis.
placement_pose(Part, Class, X, Y, Theta, Pose) :-
    must_be(atom, Part),
    must_be(atom, Class),
    must_be(number, X),
    must_be(number, Y),
    must_be(number, Theta),
    iras_call(placement_pose, [Part, Class, X, Y, Theta], Pose).
