:- begin_tests(kinematics).

:- use_module(library(lists), [member/2, subtract/3]).
:- use_module(library(apply), [maplist/2]).
:- use_module(bridge).
:- use_module(geometry).
:- use_module(kinematics).

peg_on_table(P) :-
    geometry:placement_pose(peg, peg_bottom, 0.75, 0.0, 0.0, P).

block_fixtured(FTm) :-
    geometry:fixture_poses(block, clamp, [bottom-base, yneg-fixed_jaw], _, FTm, _).

%  World z of the approach direction of grasp G of the part at pose P.
approach_z(P, Part, G, Z) :-
    geometry:pose_matrix(P, [_, _, [R20, R21, R22, _], _]),
    bridge:iras_call(grasp_info, [Part, G], Info),
    get_dict(approach, Info, [AX, AY, AZ]),
    Z is R20*AX + R21*AY + R22*AZ.

test(reachable_enumerates_grasps_none_from_below) :-
    peg_on_table(P),
    findall(G, kinematics:reachable(G, P, 0.1), Gs),
    Gs \== [],
    geometry:part_grasps(peg, All),
    subtract(Gs, All, []),
    forall(member(G, Gs), ( approach_z(P, peg, G, Z), Z < 0.5 )).

test(reachable_tests_a_bound_grasp) :-
    peg_on_table(P),
    kinematics:reachable_grasps(auto, all, P, 0.1, [], [G|_]),
    kinematics:reachable(G, P, 0.1).

test(grasps_from_under_the_table_are_not_reachable, Reached == []) :-
    peg_on_table(P),
    geometry:part_grasps(peg, All),
    findall(U, ( member(U, All),
                 approach_z(P, peg, U, Z),
                 Z > 0.9 ),               % approaching straight up, from under the table
            Under),
    Under \== [],
    kinematics:reachable_grasps(peg, Under, P, 0.1, [], Reached).

test(out_of_reach_pose_has_no_grasp, [fail]) :-
    geometry:placement_pose(peg, peg_bottom, 1.39, 0.79, 0.0, P),
    kinematics:reachable(_, P, 0.1).

test(another_part_in_the_way_removes_grasps) :-
    peg_on_table(P),
    geometry:placement_pose(block, block_bottom, 0.75, 0.06, 0.0, B),
    kinematics:reachable_grasps(auto, all, P, 0.1, [], Free),
    kinematics:reachable_grasps(auto, all, P, 0.1, [[block, B]], Crowded),
    subtract(Crowded, Free, []),
    length(Free, NF), length(Crowded, NC),
    NC < NF.

test(candidates_narrow_the_answer) :-
    peg_on_table(P),
    kinematics:reachable_grasps(auto, all, P, 0.1, [], [G1, G2|_]),
    kinematics:reachable_grasps(peg, [G2, G1], P, 0.1, [], Gs),
    Gs == [G2, G1].

test(configs_carry_joint_angles) :-
    peg_on_table(P),
    kinematics:reachable_configs(peg, all, P, 0.1, [], Cs),
    Cs = [C|_],
    get_dict(q_target, C, QT), length(QT, 6),
    get_dict(q_approach, C, QA), length(QA, 6),
    get_dict(config, C, F), atom(F),
    maplist(is_dict, Cs).

test(fixturing_from_the_clamp_approach_point) :-
    block_fixtured(FTm),
    findall(G, kinematics:reachable(G, FTm, clamp), Open),
    Open \== [],
    % the clamp closed on the block (its width, 45 mm): the moving jaw takes room
    kinematics:reachable_grasps(auto, all, FTm, clamp, [[clamp, 0.045]], Closed),
    subtract(Closed, Open, []).

test(mate_reachable_peg_into_fixtured_block) :-
    block_fixtured(FTm),
    findall(G, kinematics:mate_reachable(G, FTm, peg_in_block_hole, 0.05), Gs),
    Gs = [G1|_],
    kinematics:mate_reachable(G1, FTm, peg_in_block_hole, 0.05),
    geometry:part_grasps(peg, All),
    subtract(Gs, All, []).

test(mate_reachable_fails_for_a_block_out_of_reach, [fail]) :-
    geometry:placement_pose(block, block_bottom, 1.39, 0.79, 0.0, B),
    kinematics:mate_reachable(_, B, peg_in_block_hole, 0.05).

test(bad_candidates, [error(domain_error(grasp_ids_or_all, some))]) :-
    peg_on_table(P),
    kinematics:reachable_grasps(peg, some, P, 0.1, [], _).

test(unknown_pose, [error(python_error('UnknownName', _))]) :-
    kinematics:reachable(_, no_such_pose, 0.1).

test(negative_approach, [error(python_error('InvalidValue', _))]) :-
    peg_on_table(P),
    kinematics:reachable(_, P, -0.1).

:- end_tests(kinematics).
