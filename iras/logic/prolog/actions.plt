:- begin_tests(actions).

:- use_module(library(lists), [member/2, memberchk/2]).
:- use_module(library(apply), [maplist/2]).
:- use_module(actions).

six([locate, pickup, putdown, fixture, unfixture, assemble]).

test(six_actions_have_rules) :-
    six(Names),
    forall(member(N, Names),
           ( clause(actions:rule(_, template(_, T, _, _, _, _), _), _), functor(T, N, _) )).

test(templates_are_well_formed_in_spar_form) :-
    forall(clause(actions:rule(_, T, P), _),
           \+ actions:template_problem(T, P, _)).

test(fixture_semantics, [Pre =@= [available(F, yes), holding(O, G, L)],
                         Add =@= [fixtured(O, F, C, P, Fp), gripper(open), available(F, no)],
                         Del =@= [holding(O, G, L), gripper(closed), available(F, yes)]]) :-
    action_semantics(fixture(O, F, C, P, Fp), Pre, Add, Del, _).

test(pickup_forgets_the_pose) :-
    action_semantics(pickup(O, _, P), Pre, _, Del, _),
    memberchk(located(O, P), Pre),
    memberchk(located(O, P), Del),
    memberchk(loose(O), Del).

test(locate_has_no_precondition, Pre == []) :-
    action_semantics(locate(_, _), Pre, _, _, _).

test(assemble_needs_hand_and_base) :-
    forall(action_semantics(assemble(H, _, _, _), Pre, _, Del, _),
           ( memberchk(holding(H, _, _), Pre), memberchk(holding(H, _, _), Del) )).

test(member_constraint, [V == X, L == [g1, g2]]) :-
    label_constraint(member(X, [g1, g2]), V, L).

test(same_pose_constraint, L == [tm_1]) :-
    label_constraint(same_pose(_, tm_1), _, L).

test(in_pose_class_constraint, L == [c1, c2]) :-
    label_constraint(in_pose_class(_, [c1, c2]), _, L).

test(unknown_constraint, [fail]) :-
    label_constraint(near(_, _), _, _).

test(why_not_missing_fixture, R == no_such_fixture(vise)) :-
    why_not(fixtured(block, vise, [], _, _), R).

test(why_not_missing_area, R == no_such_area(shelf)) :-
    why_not(placed(block, shelf, c, _), R).

test(why_not_names_the_unknown_part_of_an_assembly_not_its_name,
     R == unknown_part(gizmo)) :-
    why_not(assembled(peg_on_gizmo, gripper_held_object(peg),
                      placed_object(gizmo, regrasp_area, gizmo_bottom),
                      mate_faces([]), mate_transform(peg_in_block_hole),
                      mate_vector([0, 0, -1])), R).

test(why_not_gives_the_text_of_a_python_error,
     [cleanup(actions:clear_geometry_memo)]) :-  % leave no remembered failure behind
    actions:clear_geometry_memo,
    \+ actions:geo(mate_grasps(peg, no_such_mate, none, []), _),
    why_not(assembled(x, gripper_held_object(peg),
                      placed_object(block, regrasp_area, block_bottom),
                      mate_faces([]), mate_transform(no_such_mate),
                      mate_vector([0, 0, -1])), geometry(_, Msg)),
    sub_atom(Msg, 0, _, _, 'UnknownName: '),
    sub_atom(Msg, _, _, _, no_such_mate),
    \+ sub_atom(Msg, _, _, _, '<py_'),
    !.

test(no_rule_for_unknown_fixture, [fail]) :-
    apply_rule(fixtured(block, vise, [bottom-base], _, _), _, _).

test(ill_formed_template_raises_naming_rule,
     [error(domain_error(action_template, preconditions_not_a_list(oops)), _)]) :-
    setup_call_cleanup(
        assertz(actions:rule(x_bad, template(_, x_bad, oops, none, [], []), [])),
        apply_rule(x_bad, _, _),
        retractall(actions:rule(x_bad, _, _))).

test(template_with_bound_id_is_rejected, [error(domain_error(action_template, action_id_bound(a7)), _)]) :-
    setup_call_cleanup(
        assertz(actions:rule(x_id, template(a7, x_id, [], none, [], []), [])),
        apply_rule(x_id, _, _),
        retractall(actions:rule(x_id, _, _))).

test(rule_file_checked, Msgs = [problem(_, 3, _)]) :-
    tmp_file_stream(text, File, S),
    format(S, "rule(x_ok, template(_, x_ok, [], none, [x_ok], []), []).~n~n", []),
    format(S, "rule(x_bad2, template(_, x_bad2, [not_a_goal], none, [], []), []).~n", []),
    close(S),
    setup_call_cleanup(
        load_files(actions:File, []),
        check_rule_file(File, Msgs),
        ( unload_file(File), delete_file(File) )).

test(rule_file_problems_of_every_kind, Lines == [1, 2, 3, 4]) :-
    tmp_file_stream(text, File, S),
    format(S, "rule(x_a, template(a1, x_a, [], none, [x_a], []), []).~n", []),
    format(S, "rule(x_b, template(_, x_b, [goal(_, _, [], [], [])], none, [x_b], []), []).~n", []),
    format(S, "rule(x_c, template(_, x_c, [], none, x_c, []), []).~n", []),
    format(S, "rule(x_d, template(_, x_d, [], none, [x_d], []), not_a_list).~n", []),
    close(S),
    setup_call_cleanup(
        load_files(actions:File, []),
        ( check_rule_file(File, Ps),
          findall(L, member(problem(_, L, _), Ps), Lines0),
          sort(Lines0, Lines) ),
        ( unload_file(File), delete_file(File) )).

test(rule_file_without_rules, [Msgs = [problem(_, 0, _)]]) :-
    tmp_file_stream(text, File, S),
    format(S, "helper(1).~n", []),
    close(S),
    setup_call_cleanup(
        load_files(actions:File, []),
        check_rule_file(File, Msgs),
        ( unload_file(File), delete_file(File) )).

test(geometry_failure_is_remembered) :-
    \+ geo(pose_classes(no_such_part_xyz), _),
    actions:geo_failure(pose_classes(no_such_part_xyz), Msg),
    atom(Msg).

test(clamp_is_not_a_part, [fail]) :-
    known_part(clamp).

%  With the geometry layer's predicates (iras/geometry/predicates.py).

test(known_parts) :-
    known_part(peg),
    known_part(block),
    known_part(peg_3),            % an instance of the model peg
    \+ known_part(gizmo).

test(locate_posts_the_stable_pose_classes, [Cs == Classes]) :-
    apply_rule(located(peg, P), template(_, locate(peg, P), [], _, [located(peg, P)], []),
               Posted),
    memberchk(in_pose_class(P, Cs), Posted),
    geo(pose_classes(peg), Classes),
    Classes = [_|_].

test(fixture_rule_computes_ptm_ftm_okgrasps) :-
    Pairs = [bottom-base, yneg-fixed_jaw],
    apply_rule(fixtured(block, clamp, Pairs, P, FP), T, Posted),
    T = template(_, fixture(block, clamp, Pairs, P, FP), Pre, Unc, _, _),
    geo(fixture_poses(block, clamp, Pairs), [PTm, FTm, Wo]),
    memberchk(same_pose(P, PTm), Posted),
    memberchk(same_pose(FP, FTm), Posted),
    PTm \== FTm,
    Unc = uncertainty_check(fixture, [clamp, _, PTm, Wo]),
    memberchk(goal(_, _, [holding(block, G, _)], [member(G, Ok)], [reachable(G, P, _)]), Pre),
    geo(fixture_grasps(block, clamp, Pairs), Ok),
    Ok = [_|_].

test(pickup_grasps_cover_every_class) :-
    apply_rule(holding(peg, G, _), template(_, pickup(peg, G, _), _, _, _, _), Posted),
    memberchk(member(G, Grasps), Posted),
    forall(( geo(pose_classes(peg), Cs), member(C, Cs), geo(pickup_grasps(peg, C), Gs),
             member(X, Gs) ),
           memberchk(X, Grasps)).

test(impossible_contact_pairs_fail_with_reason) :-
    \+ apply_rule(fixtured(block, clamp, [bottom-base, top-base], _, _), _, _),
    why_not(fixtured(block, clamp, [bottom-base, top-base], _, _), R),
    R = geometry(_, Msg),
    atom(Msg).

test(initial_state_has_loose_parts_only_of_the_goal, [Loose == [loose(peg)]]) :-
    initial_state([holding(peg, _, _)], F),
    findall(loose(X), member(loose(X), F), Loose).

:- end_tests(actions).
