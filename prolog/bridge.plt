:- begin_tests(bridge).

:- use_module(library(lists), [member/2]).
:- use_module(bridge).

%  A rule that calls a registered Python predicate and uses its result.
norm_above(X, Y, Min) :-
    bridge:iras_call(hypot, [X, Y], H),
    H > Min.

test(python_result, H =:= 5.0) :-
    bridge:iras_call(hypot, [3, 4], H).

test(rule_calls_python) :-
    norm_above(3, 4, 4.9).

test(rule_calls_python_fails, [fail]) :-
    norm_above(3, 4, 5.1).

test(python_error_is_prolog_error,
     [error(python_error('InvalidValue', _))]) :-
    bridge:iras_call(hypot, [nan, 1], _).

test(unknown_predicate, [error(python_error('UnknownPredicate', _))]) :-
    bridge:iras_call(no_such_predicate, [], _).

test(bad_name, [error(type_error(atom, 42))]) :-
    bridge:iras_call(42, [], _).

test(dict_result, V == true) :-
    bridge:iras_call(versions, [], D),
    is_dict(D),
    get_dict(janus_swi, D, J),
    ( atom(J) -> V = true ; V = false ).

test(caught_python_error, Caught == yes) :-
    catch(bridge:iras_call(hypot, [nan, 1], _),
          error(python_error(_, _), _),
          Caught = yes).

:- end_tests(bridge).
