:- begin_tests(geometry).

:- use_module(library(lists), [member/2, subtract/3, nth0/3, sum_list/2]).
:- use_module(library(apply), [maplist/2]).
:- use_module(bridge).
:- use_module(geometry).

goal_pairs([bottom-base, yneg-fixed_jaw]).

test(pose_classes) :-
    geometry:pose_classes(block, Cs),
    length(Cs, N), N >= 3,
    memberchk(block_bottom, Cs),
    maplist(atom, Cs).

test(pose_class_probabilities_sum_to_one, S =:= 1.0) :-
    bridge:iras_call(pose_class_probabilities, [peg], Ps),
    findall(P, member(_-P, Ps), L),
    sum_list(L, S0),
    S is round(S0 * 1.0e9) / 1.0e9.

test(pickup_grasps_subset_of_part_grasps) :-
    geometry:part_grasps(peg, All),
    geometry:pose_classes(peg, Cs),
    forall(member(C, Cs),
           ( geometry:pickup_grasps(peg, C, Gs),
             Gs \== [],
             subtract(Gs, All, []) )).

test(unknown_class_is_an_error, [error(python_error('UnknownName', _))]) :-
    geometry:pickup_grasps(block, block_lid, _).

test(fixture_poses) :-
    goal_pairs(Pairs),
    geometry:fixture_poses(block, clamp, Pairs, PTm, FTm, Wo),
    atom(PTm), atom(FTm), PTm \== FTm,
    abs(Wo - 0.045) < 1.0e-9,
    % the same call gives the same ids
    geometry:fixture_poses(block, clamp, Pairs, PTm, FTm, _),
    % FTm is the block on the base plate (z = 0.01), bottom face down
    geometry:pose_matrix(FTm, [_, _, [_, _, Z33, Z], _]),
    abs(Z - 0.01) < 1.0e-9,
    abs(Z33 - 1.0) < 1.0e-9.

test(fixture_poses_as_actions_calls_it) :-
    goal_pairs(Pairs),
    bridge:iras_call(fixture_poses, [block, clamp, Pairs], [P, F, W]),
    atom(P), atom(F), number(W).

test(coplanar_pairs_raise, [error(python_error('CoplanarFacePairs', _))]) :-
    geometry:fixture_poses(block, clamp, [bottom-base, top-fixed_jaw], _, _, _).

test(bad_pairs_raise, [error(python_error('InvalidValue', _))]) :-
    geometry:fixture_poses(block, clamp, [bottom, yneg], _, _, _).

test(fixture_grasps) :-
    goal_pairs(Pairs),
    geometry:fixture_grasps(block, clamp, Pairs, Ok),
    Ok \== [],
    geometry:part_grasps(block, All),
    subtract(Ok, All, []),
    length(Ok, NOk), length(All, NAll), NOk < NAll.

test(mate_grasps) :-
    goal_pairs(Pairs),
    geometry:mate_grasps(peg, peg_in_block_hole, none, [], Free),
    geometry:mate_grasps(peg, peg_in_block_hole, clamp, Pairs, Fixtured),
    Free \== [], Fixtured \== [],
    subtract(Fixtured, Free, []).

test(mate_of_other_part, [error(python_error('InvalidValue', _))]) :-
    geometry:mate_grasps(block, peg_in_block_hole, none, [], _).

test(mate_transform_and_vector) :-
    geometry:mate_transform(peg_in_block_hole, [R0, _, R2, R3]),
    R3 == [0.0, 0.0, 0.0, 1.0],
    nth0(3, R2, Z), abs(Z - 0.07) < 1.0e-9,
    nth0(0, R0, Xx), abs(Xx - 1.0) < 1.0e-9,
    geometry:mate_vector(peg_in_block_hole, [VX, VY, VZ]),
    abs(VX) < 1.0e-12, abs(VY) < 1.0e-12, abs(VZ + 1.0) < 1.0e-12.

test(approach_point) :-
    geometry:approach_point(clamp, [X, Y, Z]),
    abs(X - 0.75) < 1.0e-9, abs(Y - 0.58) < 1.0e-9, abs(Z - 0.30) < 1.0e-9.

test(in_pose_class) :-
    geometry:placement_pose(block, block_bottom, 0.7, 0.0, 0.3, P),
    geometry:in_pose_class(P, [block_top, block_bottom]),
    \+ geometry:in_pose_class(P, [block_top]),
    geometry:pose_class_of(block, P, block_bottom).

test(same_pose) :-
    geometry:placement_pose(block, block_bottom, 0.7, 0.0, 0.3, P1),
    geometry:placement_pose(block, block_bottom, 0.7, 0.0, 0.3, P2),
    P1 == P2,
    geometry:placement_pose(block, block_bottom, 0.7, 0.0, 0.8, P3),
    geometry:same_pose(P1, P2),
    \+ geometry:same_pose(P1, P3),
    % the block's half-turn symmetry about its hole axis: yaw and yaw + pi are one pose
    Yaw is 0.3 + pi,
    geometry:placement_pose(block, block_bottom, 0.7, 0.0, Yaw, P4),
    geometry:same_pose(P1, P4),
    geometry:pose_matrix(P1, M1),
    geometry:same_pose(M1, P1).

test(unknown_pose, [error(python_error('UnknownName', _))]) :-
    geometry:pose_matrix(no_such_pose, _).

test(grasp_info) :-
    geometry:part_grasps(block, [G|_]),
    bridge:iras_call(grasp_info, [block, G], D),
    get_dict(width, D, W), W > 0,
    get_dict(t_part_tcp, D, T), length(T, 4).

test(type_checked, [error(type_error(atom, 3))]) :-
    geometry:pose_classes(3, _).

% a name the database does not have is a Python error that names it, for every kind of
% name the predicates take
test(unknown_part, [error(python_error('UnknownPart', _))]) :-
    geometry:pose_classes(anvil, _).

test(unknown_part_in_pickup, [error(python_error('UnknownPart', _))]) :-
    geometry:pickup_grasps(anvil, anvil_bottom, _).

test(unknown_fixture, [error(python_error('UnknownName', _))]) :-
    goal_pairs(Pairs),
    geometry:fixture_poses(block, vise, Pairs, _, _, _).

test(unknown_part_face, [error(python_error('UnknownFace', _))]) :-
    geometry:fixture_grasps(block, clamp, [lid-base, yneg-fixed_jaw], _).

test(unknown_fixture_face, [error(python_error('UnknownFace', _))]) :-
    geometry:fixture_poses(block, clamp, [bottom-floor, yneg-fixed_jaw], _, _, _).

test(unknown_mate, [error(python_error('UnknownName', _))]) :-
    geometry:mate_transform(peg_in_anvil, _).

test(unknown_grasp, [error(python_error('UnknownName', _))]) :-
    bridge:iras_call(grasp_info, [block, block_g99999], _).

test(bad_matrix_pose, [error(python_error('InvalidValue', _))]) :-
    geometry:same_pose([[1, 0, 0], [0, 1, 0]], [[1, 0, 0], [0, 1, 0]]).

test(too_wide_for_the_clamp, [error(python_error('FixturePoseError', _))]) :-
    geometry:fixture_poses(block, clamp, [bottom-base, xneg-fixed_jaw], _, _, _).

:- end_tests(geometry).
