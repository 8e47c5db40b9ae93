:- module(kinematics,
          [ reachable/3,               % ?Grasp, +Pos, +ApproachPt
            reachable/4,               % ?Grasp, +Pos, +ApproachPt, +Obstacles
            reachable_grasps/6,        % +Part, +Candidates, +Pos, +ApproachPt, +Obstacles, -Grasps
            reachable_configs/6,       % +Part, +Candidates, +Pos, +ApproachPt, +Obstacles, -Configs
            mate_reachable/4,          % ?Grasp, +FixPos, +MateTm, +Approach
            mate_reachable/5,          % ?Grasp, +FixPos, +MateTm, +Approach, +Obstacles
            mate_reachable_grasps/6    % +Mate, +Candidates, +FixPos, +Approach, +Obstacles, -Grasps
          ]).

/** <module> The kinematic constraints of the paper's Fig. 6, as Prolog predicates

reachable(Grasp, Pos, ApproachPt) and mate_reachable(Grasp, FixPos, MateTm,
Approach) over the Python predicates of `iras.kinematics.predicates`,
reached through bridge:iras_call/3. The whole grasp set is checked in one
Python call (closed-form IK and collision checks batched over the grasps);
with Grasp unbound the predicates enumerate the feasible grasps, with Grasp
bound they test that one grasp.

Arguments: Pos and FixPos are pose ids of geometry's pose table
(`pos_peg_1`, `ftm_block_clamp_84147005bf`) or four rows of a world 4x4 (m).
ApproachPt is a distance (m) back along the grasp's approach axis, a world
point `[X, Y, Z]` or a fixture name (its approach point). MateTm is a mate
id (`peg_in_block_hole`); Approach is a distance (m) back against the
mate's insertion direction or `[DX, DY, DZ]` in the fixed part's frame.
Obstacles is a list of `[Part, Pose]` (other parts) and `[Fixture,
Opening]` (jaw opening, m). The planner posts these constraints; the
execution planner evaluates them (Sec. VII, VIII).
*/

:- use_module(library(error), [must_be/2, domain_error/2]).
:- use_module(library(lists), [member/2]).
:- use_module(bridge, [iras_call/3]).

%!  reachable(?Grasp:atom, +Pos, +ApproachPt) is nondet.
%
%   The arm reaches ApproachPt and the grasp pose of Grasp with the part at
%   Pos in one configuration family, within the joint limits, free of the
%   table, the fixtures and the part (Fig. 6 a, b). Pos must be a pose id
%   registered with its part, or Grasp must be bound.
%
%   ```
%   ?- geometry:placement_pose(peg, peg_bottom, 0.75, 0.0, 0.0, P),
%      reachable(G, P, 0.1).
%   G = peg_g1 ;
%   ...
%   ```
reachable(Grasp, Pos, ApproachPt) :-
    reachable(Grasp, Pos, ApproachPt, []).

%!  reachable(?Grasp:atom, +Pos, +ApproachPt, +Obstacles:list) is nondet.
%
%   As reachable/3, with the other parts and fixture openings of
%   Obstacles in the cell.
reachable(Grasp, Pos, ApproachPt, Obstacles) :-
    must_be(list, Obstacles),
    candidates(Grasp, Candidates),
    reachable_grasps(auto, Candidates, Pos, ApproachPt, Obstacles, Grasps),
    member(Grasp, Grasps).

%!  reachable_grasps(+Part:atom, +Candidates, +Pos, +ApproachPt,
%!                   +Obstacles:list, -Grasps:list(atom)) is det.
%
%   Grasps are the Candidates (a list of grasp ids, or `all`) of Part
%   (`auto`: the part registered with Pos) that satisfy reachable/4, in
%   the order given.
reachable_grasps(Part, Candidates, Pos, ApproachPt, Obstacles, Grasps) :-
    must_be(atom, Part),
    check_candidates(Candidates),
    must_be(list, Obstacles),
    iras_call(reachable_grasps, [Part, Candidates, Pos, ApproachPt, Obstacles], Grasps).

%!  reachable_configs(+Part:atom, +Candidates, +Pos, +ApproachPt,
%!                    +Obstacles:list, -Configs:list(dict)) is det.
%
%   Configs has one dict per grasp of reachable_grasps/6, with keys
%   `grasp`, `config` (the configuration family, e.g. `'right-up-noflip'`),
%   `q_approach` and `q_target` (joint angles, rad).
reachable_configs(Part, Candidates, Pos, ApproachPt, Obstacles, Configs) :-
    must_be(atom, Part),
    check_candidates(Candidates),
    must_be(list, Obstacles),
    iras_call(reachable_configs, [Part, Candidates, Pos, ApproachPt, Obstacles], Configs).

%!  mate_reachable(?Grasp:atom, +FixPos, +MateTm:atom, +Approach) is nondet.
%
%   Holding the mate's part with Grasp, the arm reaches the mated pose on
%   the fixed part at FixPos and the approach pose Approach away from it
%   in one configuration family, within limits, with arm, gripper and held
%   part free of the cell (the held part may touch the fixed part at the
%   mate) (Fig. 6 c).
mate_reachable(Grasp, FixPos, MateTm, Approach) :-
    mate_reachable(Grasp, FixPos, MateTm, Approach, []).

%!  mate_reachable(?Grasp:atom, +FixPos, +MateTm:atom, +Approach,
%!                 +Obstacles:list) is nondet.
%
%   As mate_reachable/4, with the Obstacles in the cell.
mate_reachable(Grasp, FixPos, MateTm, Approach, Obstacles) :-
    must_be(list, Obstacles),
    candidates(Grasp, Candidates),
    mate_reachable_grasps(MateTm, Candidates, FixPos, Approach, Obstacles, Grasps),
    member(Grasp, Grasps).

%!  mate_reachable_grasps(+Mate:atom, +Candidates, +FixPos, +Approach,
%!                        +Obstacles:list, -Grasps:list(atom)) is det.
%
%   Grasps are the Candidates (ids or `all`) of the held part of Mate that
%   satisfy mate_reachable/5.
mate_reachable_grasps(Mate, Candidates, FixPos, Approach, Obstacles, Grasps) :-
    must_be(atom, Mate),
    check_candidates(Candidates),
    must_be(list, Obstacles),
    iras_call(mate_reachable_grasps, [Mate, Candidates, FixPos, Approach, Obstacles],
              Grasps).

candidates(Grasp, Candidates) :-
    (   var(Grasp)
    ->  Candidates = all
    ;   must_be(atom, Grasp),
        Candidates = [Grasp]
    ).

check_candidates(all) :- !.
check_candidates(Candidates) :-
    (   is_list(Candidates)
    ->  true
    ;   domain_error(grasp_ids_or_all, Candidates)
    ).
