:- begin_tests(goals).

:- use_module(library(lists), [member/2, memberchk/2, nth1/3]).
:- use_module(library(apply), [maplist/2]).
:- use_module(goals).

test(every_named_goal_is_a_list_of_fluents) :-
    forall(goal_name(N),
           ( goal(N, G), is_list(G), G \== [], maplist(callable, G) )).

test(paper_goal_fixes_block_in_clamp, [nondet]) :-
    goal(peg_in_block_clamp, [assembled(_, gripper_held_object(peg), fixtured_object(block),
                                        _, _, _, fixture(clamp),
                                        contact_face_pairs(Pairs))]),
    memberchk(bottom-base, Pairs).

test(table_goal_needs_no_fixture, [nondet]) :-
    goal(peg_in_block_table, [G]),
    \+ sub_term(fixture(_), G).

test(kpeg_sizes, Ns == [1, 2, 3, 4, 5, 6]) :-
    findall(N, ( member(K, [1, 2, 3, 4, 5, 6]), kpeg_goal(K, G), length(G, N) ), Ns).

test(kpeg_pegs_distinct) :-
    kpeg_goal(6, G),
    findall(P, member(assembled(_, gripper_held_object(P), _, _, _, _, _, _), G), Ps),
    sort(Ps, S),
    length(S, 6).

test(kpeg_holes_distinct) :-
    kpeg_goal(3, G),
    findall(F, member(assembled(_, _, _, mate_faces(F), _, _, _, _), G), Fs),
    sort(Fs, S),
    length(S, 3).

test(kpeg_named_goal_matches, G1 == G2) :-
    goal(kpeg_4, G1),
    kpeg_goal(4, G2).

test(kpeg_too_large, [error(domain_error(between(1, 6), 7))]) :-
    kpeg_goal(7, _).

test(kpeg_not_an_integer, [error(type_error(positive_integer, x))]) :-
    kpeg_goal(x, _).

test(unknown_goal_name, [fail]) :-
    goal(no_such_goal, _).

:- end_tests(goals).
