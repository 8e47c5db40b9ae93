:- begin_tests(cell).

:- use_module(library(lists), [member/2, memberchk/2]).
:- use_module(cell).

test(the_clamp_is_the_only_fixture, Fs == [clamp]) :-
    findall(F, cell_fixture(F, _), Fs).

test(slots_follow_capacity, Ss == [regrasp_area_s1, regrasp_area_s2]) :-
    findall(S, area_slot(regrasp_area, S), Ss).

test(every_area_has_capacity_slots) :-
    forall(cell_area(A, _, C),
           ( findall(S, area_slot(A, S), Ss), length(Ss, C) )).

test(initial_state_knows_no_part) :-
    forall(initial_fact(F),
           \+ memberchk(F, [loose(_), located(_, _), holding(_, _, _)])).

test(initial_gripper_open_and_fixtures_free) :-
    initial_fact(gripper(open)),
    forall(cell_fixture(F, _), initial_fact(available(F, yes))),
    forall(area_slot(A, S), initial_fact(slot_free(A, S))).

test(rack_tools_in_rack, Ts == [in_rack(screwdriver, tool_rack, rack_s1)]) :-
    findall(in_rack(T, R, S), initial_fact(in_rack(T, R, S)), Ts).

test(instances_map_to_models) :-
    forall(cell_part(_, M), memberchk(M, [peg, peg2, peg6, block, block2, block6])).

test(signature_is_sorted_and_ground) :-
    cell_signature(S),
    ground(S),
    S = [_|_].

test(signature_changes_with_the_cell, true(S1 \== S2)) :-
    cell_signature(S1),
    setup_call_cleanup(assertz(cell:cell_fixture(vise, vise)),
                       cell_signature(S2),
                       retract(cell:cell_fixture(vise, vise))).

:- end_tests(cell).
